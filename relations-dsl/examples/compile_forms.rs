//! Compiles every `.rel` file given on the command line and prints op counts and timings.
fn main() {
    for path in std::env::args().skip(1) {
        let src = std::fs::read_to_string(&path).expect("readable file");
        let t = std::time::Instant::now();
        let dir = std::path::Path::new(&path).parent();
        match relations_dsl::compile_with(&src, &|base| relations_dsl::library::sibling(dir, base))
        {
            Ok(c) => {
                let r = &c.roots;
                let p = &c.program;
                let flat = relations_dsl::compiled::Roots::flat;
                println!(
                    "{path}: m={} eval={} js={} jr={} h={} all={} ({:.1} ms)",
                    c.ir.dim(),
                    p.counts(&r.value).total(),
                    p.counts(&flat(&r.jac_subject)).total(),
                    p.counts(&flat(&r.jac_reference)).total(),
                    p.counts(&r.curvature).total(),
                    p.counts(&r.all()).total(),
                    t.elapsed().as_secs_f64() * 1e3
                );
            }
            Err(e) => println!("{}", e.render(&path, &src)),
        }
    }
}
