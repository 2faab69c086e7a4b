//! E2 (Table IV, left columns): rank/nullity of stacked equality Jacobians in the 6-D local
//! displacement space of one body, kernel residuals across rank tolerances, and the
//! feasible-tangent test of a unilateral contact.

use nalgebra::{DMatrix, Matrix6, UnitQuaternion, Vector3};
use relations::Twist;
use relations::dynamic::{DynEvaluation, DynForm};
use relations::primitive::{AnyPrimitive, Direction, Line, Plane, Point};
use relations_core::sample::Sampler;
use serde::Serialize;

use crate::e2::invariance::ground_branch;
use crate::geometry::twist_transfer;

/// Rank tolerances of the table.
pub const TOLERANCES: [f64; 3] = [1e-7, 1e-8, 1e-9];
/// Largest kernel residual accepted.
pub const RESIDUAL_THRESHOLD: f64 = 1e-12;

/// One stacked relation: a form, its grounded operands, and the anchor its Jacobian is at.
struct Term {
    form: &'static dyn DynForm,
    subject: AnyPrimitive,
    reference: AnyPrimitive,
    params: Vec<f64>,
}

impl Term {
    fn new(
        form: &'static dyn DynForm,
        subject: AnyPrimitive,
        reference: AnyPrimitive,
        params: Vec<f64>,
    ) -> Self {
        Term {
            form,
            subject,
            reference,
            params,
        }
    }

    /// The form evaluated at its grounded branch, at rest.
    fn evaluate(&self) -> DynEvaluation {
        let z = ground_branch(self.form, &self.subject, &self.reference, &self.params);
        let rest = Twist::zeros();
        self.form
            .evaluate(
                &self.subject,
                &self.reference,
                z,
                &self.params,
                &rest,
                &rest,
            )
            .expect("kinds match")
    }

    /// The subject Jacobian moved to the common body anchor.
    fn jacobian_at(&self, body: Vector3<f64>) -> DMatrix<f64> {
        let e = self.evaluate();
        let j = DMatrix::from_fn(e.dim, 6, |i, k| e.jac_subject[i][k]);
        let anchor = self.subject.anchor().unwrap_or(body);
        let transfer: Matrix6<f64> = twist_transfer(anchor, body);
        j * DMatrix::from_fn(6, 6, |i, k| transfer[(i, k)])
    }

    fn value(&self) -> f64 {
        self.evaluate().value()[0]
    }
}

/// One row of the composition table.
#[derive(Clone, Debug, Serialize)]
pub struct CompositionRow {
    /// Composition name.
    pub name: String,
    /// The stacked forms.
    pub forms: Vec<String>,
    /// Expected rank/nullity.
    pub expected: (usize, usize),
    /// Rank/nullity at each tolerance.
    pub measured: Vec<(f64, usize, usize)>,
    /// Worst kernel residual over tolerances and configurations: max of ‖J_i K‖ over the
    /// composed kernel K and ‖P_K − P_∩‖ against the intersection of the separate kernels.
    pub kernel_residual: f64,
    /// Largest |J v| of the progress direction under the alignment relations (free for them).
    pub progress_null_response: f64,
    /// For the contact case: feasible probe accepted, opposite probe rejected.
    pub contact_probes: Option<(bool, bool)>,
    /// Configurations evaluated.
    pub configurations: usize,
    /// Everything as expected.
    pub pass: bool,
}

fn intersection(parts: &[DMatrix<f64>], tol: f64) -> DMatrix<f64> {
    let mut basis = DMatrix::<f64>::identity(6, 6);
    for j in parts {
        if basis.ncols() == 0 {
            break;
        }
        let restricted = j * &basis;
        let c = kernel(&restricted, tol);
        basis = &basis * c;
        // Re-orthonormalise.
        if basis.ncols() > 0 {
            basis = basis.qr().q();
        }
    }
    basis
}

/// Orthonormal basis of the directions `a` maps to (numerically) zero: right singular vectors
/// with singular value at most `tol`, the rows padded so that every column has one.
fn kernel(a: &DMatrix<f64>, tol: f64) -> DMatrix<f64> {
    let n = a.ncols();
    if n == 0 {
        return DMatrix::zeros(0, 0);
    }
    let rows = a.nrows().max(n);
    let padded = DMatrix::from_fn(rows, n, |i, k| if i < a.nrows() { a[(i, k)] } else { 0.0 });
    let svd = padded.svd(false, true);
    let vt = svd.v_t.expect("requested");
    let cols: Vec<_> = (0..n)
        .filter(|&i| svd.singular_values[i] <= tol)
        .map(|i| vt.row(i).transpose())
        .collect();
    if cols.is_empty() {
        DMatrix::zeros(n, 0)
    } else {
        DMatrix::from_columns(&cols)
    }
}

fn projector(b: &DMatrix<f64>) -> DMatrix<f64> {
    if b.ncols() == 0 {
        DMatrix::zeros(6, 6)
    } else {
        b * b.transpose()
    }
}

/// A scenario builds the stacked equality relations, the body anchor and the progress twist.
type Build = fn(&mut Sampler) -> (Vec<Term>, Vector3<f64>, Twist);

struct Scenario {
    name: &'static str,
    expected: (usize, usize),
    /// Stacked equality relations and the body anchor; the progress twist.
    build: Build,
}

fn tilt(rng: &mut Sampler, max_rad: f64) -> UnitQuaternion<f64> {
    let axis = Vector3::from(rng.unit());
    UnitQuaternion::from_scaled_axis(axis * rng.uniform(0.0, max_rad))
}

fn jitter(rng: &mut Sampler, max_m: f64) -> Vector3<f64> {
    Vector3::from(rng.unit()) * rng.uniform(0.0, max_m)
}

fn align_insert(rng: &mut Sampler) -> (Vec<Term>, Vector3<f64>, Twist) {
    // A nut's bore axis above a peg, nearly aligned (2 mm, 1°), during the insertion stage.
    let peg = Line::new(Vector3::new(0.5, 0.1, 0.0), Vector3::z()).expect("unit");
    let nut_point = Vector3::new(0.5, 0.1, 0.12) + jitter(rng, 0.002);
    let nut_axis = tilt(rng, 1f64.to_radians()) * Vector3::z();
    let nut = Line::new(nut_point, nut_axis).expect("unit");
    let terms = vec![Term::new(
        &relations::forms::LINE_COINCIDENCE,
        AnyPrimitive::Line(nut),
        AnyPrimitive::Line(peg),
        vec![],
    )];
    let progress = Twist::new(0.0, 0.0, 0.0, nut_axis.x, nut_axis.y, nut_axis.z);
    (terms, nut_point, progress)
}

fn align_traverse(rng: &mut Sampler) -> (Vec<Term>, Vector3<f64>, Twist) {
    // A blade whose plane coincides with the cut plane and whose edge touches the board.
    let cut = Plane::new(Vector3::new(0.45, 0.0, 0.05), Vector3::y()).expect("unit");
    let board = Plane::new(Vector3::new(0.45, 0.0, 0.0), Vector3::z()).expect("unit");
    let rot = tilt(rng, 1f64.to_radians());
    let blade_center = Vector3::new(0.45, 0.0, 0.05) + jitter(rng, 0.002);
    let edge = blade_center + rot * Vector3::new(0.0, 0.0, -0.05);
    let blade = Plane::new(blade_center, rot * Vector3::y()).expect("unit");
    let terms = vec![
        Term::new(
            &relations::forms::PLANE_COINCIDENCE,
            AnyPrimitive::Plane(blade.clone()),
            AnyPrimitive::Plane(cut),
            vec![0.0],
        ),
        Term::new(
            &relations::forms::POINT_PLANE_GAP,
            AnyPrimitive::Point(Point::new(edge).expect("finite")),
            AnyPrimitive::Plane(board.clone()),
            vec![0.0],
        ),
    ];
    let along = blade.normal().cross(&board.normal()).normalize();
    (
        terms,
        edge,
        Twist::new(0.0, 0.0, 0.0, along.x, along.y, along.z),
    )
}

fn direction_progress(rng: &mut Sampler) -> (Vec<Term>, Vector3<f64>, Twist) {
    // A carried block keeps its vertical axis up while it rises to 5 cm clearance.
    let table = Plane::new(Vector3::new(0.5, 0.0, 0.0), Vector3::z()).expect("unit");
    let rot = tilt(rng, 1f64.to_radians());
    let center = Vector3::new(0.5, 0.0, 0.06) + jitter(rng, 0.002);
    let axis = Line::new(center, rot * Vector3::z()).expect("unit");
    let bottom = center + rot * Vector3::new(0.0, 0.0, -0.025);
    let terms = vec![
        Term::new(
            &relations::forms::DIRECTIONAL_ALIGNMENT,
            AnyPrimitive::Line(axis),
            AnyPrimitive::Direction(Direction::new(Vector3::z()).expect("unit")),
            vec![],
        ),
        Term::new(
            &relations::forms::POINT_PLANE_GAP,
            AnyPrimitive::Point(Point::new(bottom).expect("finite")),
            AnyPrimitive::Plane(table),
            vec![0.05],
        ),
    ];
    (terms, center, Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0))
}

fn plane_contact(rng: &mut Sampler) -> (Vec<Term>, Vector3<f64>, Twist) {
    // A block's bottom plane kept parallel to the table while its bottom centre touches it.
    let table = Plane::new(Vector3::new(0.4, 0.1, 0.0), Vector3::z()).expect("unit");
    let rot = tilt(rng, 1f64.to_radians());
    let mut bottom = Vector3::new(0.4, 0.1, 0.0) + jitter(rng, 0.002);
    bottom.z = 0.0;
    let plane = Plane::new(bottom, rot * -Vector3::z()).expect("unit");
    let terms = vec![Term::new(
        &relations::forms::PLANE_NORMAL_ALIGNMENT,
        AnyPrimitive::Plane(plane),
        AnyPrimitive::Plane(table),
        vec![],
    )];
    (terms, bottom, Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0))
}

const SCENARIOS: [Scenario; 4] = [
    Scenario {
        name: "Align–insert (line coincidence; progress: mating axis)",
        expected: (4, 2),
        build: align_insert,
    },
    Scenario {
        name: "Align–traverse (plane coincidence + edge contact; progress: path tangent)",
        expected: (4, 2),
        build: align_traverse,
    },
    Scenario {
        name: "Directional alignment–progress (MD + CS clearance; progress: vertical)",
        expected: (3, 3),
        build: direction_progress,
    },
    Scenario {
        name: "Plane–contact (normal alignment + unilateral contact)",
        expected: (2, 4),
        build: plane_contact,
    },
];

/// Runs every composition at `configurations` seeded near-satisfied configurations.
pub fn run(seed: u64, configurations: usize) -> Vec<CompositionRow> {
    SCENARIOS
        .iter()
        .enumerate()
        .map(|(n, sc)| {
            let mut rng = Sampler::new(seed.wrapping_add(n as u64));
            let mut measured = Vec::new();
            let mut residual = 0.0f64;
            let mut progress = 0.0f64;
            let mut probes = None;
            let mut forms = Vec::new();
            let mut ok = true;
            for c in 0..configurations {
                let (terms, body, progress_twist) = (sc.build)(&mut rng);
                forms = terms
                    .iter()
                    .map(|t| t.form.info().name.to_string())
                    .collect();
                let parts: Vec<DMatrix<f64>> = terms.iter().map(|t| t.jacobian_at(body)).collect();
                let rows: usize = parts.iter().map(|p| p.nrows()).sum();
                let mut stacked = DMatrix::zeros(rows, 6);
                let mut at = 0;
                for p in &parts {
                    stacked.view_mut((at, 0), (p.nrows(), 6)).copy_from(p);
                    at += p.nrows();
                }
                for &tol in &TOLERANCES {
                    let k = kernel(&stacked, tol);
                    let nullity = k.ncols();
                    let rank = 6 - nullity;
                    if c == 0 {
                        measured.push((tol, rank, nullity));
                    }
                    ok &= (rank, nullity) == sc.expected;
                    for p in &parts {
                        if nullity > 0 {
                            residual = residual.max((p * &k).amax());
                        }
                    }
                    let inter = intersection(&parts, tol);
                    residual = residual.max((projector(&k) - projector(&inter)).amax());
                }
                // The progress direction must be free for the alignment relations (the first
                // term is always an alignment; the clearance row in MD–progress is the progress).
                let v = DMatrix::from_column_slice(6, 1, progress_twist.as_slice());
                progress = progress.max((&parts[0] * &v).amax());
                if sc.expected == (2, 4) {
                    // Unilateral contact of the bottom centre: g = signed gap ≥ 0, tested
                    // through the feasible tangent condition Dg·v ≥ 0.
                    let bottom = terms[0].subject.anchor().expect("plane anchor");
                    let contact = Term::new(
                        &relations::forms::POINT_PLANE_GAP,
                        AnyPrimitive::Point(Point::new(bottom).expect("finite")),
                        terms[0].reference.clone(),
                        vec![0.0],
                    );
                    let dg = contact.jacobian_at(body);
                    let g = contact.value();
                    let up = (&dg * &v)[0];
                    let feasible = g >= -1e-12 && up > 0.0;
                    let rejected = -up < 0.0;
                    let this = (feasible, rejected);
                    ok &= feasible && rejected;
                    probes = Some(this);
                }
            }
            ok &= residual <= RESIDUAL_THRESHOLD && progress <= RESIDUAL_THRESHOLD;
            CompositionRow {
                name: sc.name.to_string(),
                forms,
                expected: sc.expected,
                measured,
                kernel_residual: residual,
                progress_null_response: progress,
                contact_probes: probes,
                configurations,
                pass: ok,
            }
        })
        .collect()
}
