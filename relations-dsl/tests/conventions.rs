//! The conformal conventions of DESIGN.md hold in both the symbolic program and the dense
//! reference interpreter: e₀·e∞ = −1, P·π is the signed distance, P·S = ½(r² − |p − c|²),
//! up(p)·up(q) = −½|p − q|², translators move by +t and rotors follow the quaternion's
//! right-hand rule.

use relations_dsl::program::Inputs;
use relations_dsl::{Compiled, check, derivative, parser, poly, symbolic};

/// The pipeline without the proof (these probes are not relation forms).
fn unproven(body: &str, subject: &str, reference: &str) -> Compiled {
    let source = format!(
        "form probe(S: {subject}, R: {reference}) {{ {body} sense equality; rank 0; preserves nothing; complete |x| < 1 mm; }}"
    );
    let ast = parser::parse(&source).expect("parses");
    let ir = check::check(&ast, &source).expect("checks");
    let mut cas = poly::Cas::new();
    let symbols = symbolic::Symbols::declare(&mut cas, &ir);
    let d = derivative::differentiate(&mut cas, &ir, &symbols);
    Compiled::lower(ir, &cas, &symbols, &d)
}

/// Value by both paths; they must agree.
fn value(c: &Compiled, s: &[f64], r: &[f64]) -> Vec<f64> {
    let symbolic = c
        .run(&Inputs {
            subject: s,
            reference: r,
            ..Inputs::default()
        })
        .value;
    let dense: Vec<f64> = relations_dsl::reference::evaluate(&c.ir, s, r, &[], 1.0);
    for (a, b) in symbolic.iter().zip(&dense) {
        assert!((a - b).abs() < 1e-14, "symbolic {a} vs dense {b}");
    }
    symbolic
}

fn close(a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() < 1e-14, "{a:?} vs {b:?}");
    }
}

#[test]
fn null_basis_metric() {
    let c = unproven(
        "output x = [e0 | einf, einf | einf, e0 | e0, e1 | e1];",
        "Point",
        "Point",
    );
    close(&value(&c, &[0.0; 3], &[0.0; 3]), &[-1.0, 0.0, 0.0, 1.0]);
}

#[test]
fn point_products_are_distances() {
    let c = unproven("output x = [point(S) | point(R)];", "Point", "Point");
    let (p, q) = ([0.1, -0.4, 0.7], [0.5, 0.2, -0.3]);
    let d2: f64 = p.iter().zip(&q).map(|(a, b)| (a - b) * (a - b)).sum();
    close(&value(&c, &p, &q), &[-0.5 * d2]);
    let c = unproven(
        "output x = [point(S) | plane(R), point(S) | sphere(R)];",
        "Point",
        "Circle",
    );
    // Circle: centre (0, 0, 1), normal z, radius 0.5, start x.
    let circle = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.5, 1.0, 0.0, 0.0];
    let p = [0.3, 0.0, 1.2];
    close(
        &value(&c, &p, &circle),
        &[0.2, 0.5 * (0.25 - (0.09 + 0.04))],
    );
}

#[test]
fn translators_move_by_plus_t() {
    let c = unproven(
        "let T = translator(anchor(R)); output x = (T * point(S) * ~T)[vector, e0];",
        "Point",
        "Point",
    );
    close(
        &value(&c, &[0.1, 0.2, 0.3], &[1.0, -2.0, 0.5]),
        &[1.1, -1.8, 0.8, 1.0],
    );
}

#[test]
fn rotors_follow_the_quaternion() {
    // 90° about z: q = (cos 45°, 0, 0, sin 45°) takes e1 to e2 and e2 to −e1.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let c = unproven(
        "let Q = rotor(S); output x = [(Q * e1 * ~Q)[vector], (Q * e2 * ~Q)[vector]];",
        "Frame",
        "Point",
    );
    close(
        &value(&c, &[0.0, 0.0, 0.0, h, 0.0, 0.0, h], &[0.0; 3]),
        &[0.0, 1.0, 0.0, -1.0, 0.0, 0.0],
    );
}

#[test]
fn dual_lines_carry_direction_and_moment() {
    // The line through (0, 1, 0) along x: direction in the bivector part, moment p × d.
    let c = unproven("output x = line(S)[bivector, moment];", "Line", "Point");
    let out = value(&c, &[0.0, 1.0, 0.0, 1.0, 0.0, 0.0], &[0.0; 3]);
    let (dir, moment) = (&out[..3], &out[3..]);
    assert!(
        (dir[0].abs() - 1.0).abs() < 1e-14 && dir[1] == 0.0 && dir[2] == 0.0,
        "{out:?}"
    );
    // p × d = (0, 1, 0) × (1, 0, 0) = (0, 0, −1), up to the representation's overall sign.
    assert!(
        moment[0] == 0.0 && moment[1] == 0.0 && (moment[2].abs() - 1.0).abs() < 1e-14,
        "{out:?}"
    );
    assert_eq!(
        dir[0].signum() * moment[2].signum(),
        -1.0,
        "moment and direction share one sign: {out:?}"
    );
}
