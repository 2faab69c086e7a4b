//! One stacking run (seed 0, rendering off) and nothing else, for instruction-counting
//! profilers: `valgrind --tool=callgrind target/release/examples/session_profile` counts what
//! each part of `Session::step` costs beside `mj_step`, in a run where `taskmap bench sim`'s
//! timed and replayed passes would multiply the count sixfold. An optional argument picks
//! another family of `examples/` (its scene of the same name).

fn main() -> Result<(), String> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "stacking".into());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let family = experiments::reuse::load_topology(
        &root,
        (&name, sim::session::default_robot().as_str()),
        &format!("examples/{name}.topology.json"),
    )?;
    let options = sim::session::RunOptions {
        video: false,
        ..Default::default()
    };
    let report = sim::session::run(&family.typed, &family.catalog, &family.xml, &options, None)
        .map_err(|e| e.to_string())?;
    println!(
        "{name}: {:.2} s simulated, {}",
        report.duration,
        if report.success { "success" } else { "FAILED" }
    );
    Ok(())
}
