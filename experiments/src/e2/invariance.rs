//! E2 (Table III): task-map invariance and differential consistency of the eight forms.

use nalgebra::{DMatrix, DVector};
use relations::dynamic::{DynEvaluation, DynForm};
use relations::motion::local_motion;
use relations::primitive::AnyPrimitive;
use relations::{Sign, Twist};
use relations_core::sample::Sampler;
use serde::Serialize;

use crate::geometry::{null_twists, probe_motions};

/// The eight geometric relation forms of the paper's Table II, in table order.
pub const PAPER_FORMS: [&str; 8] = [
    "line_parallelism",
    "line_coincidence",
    "plane_normal_alignment",
    "plane_coincidence",
    "directional_alignment",
    "point_plane_gap",
    "circle_incidence",
    "circle_traversal",
];

/// Thresholds of the paper.
pub const NULL_THRESHOLD: f64 = 1e-8;
/// Finite-difference threshold.
pub const FD_THRESHOLD: f64 = 1e-6;
/// Rank cutoff.
pub const RANK_CUTOFF: f64 = 1e-8;
/// Finite-difference step.
pub const FD_STEP: f64 = 1e-5;
/// Translation probe (m).
pub const PROBE_M: f64 = 0.02;
/// Rotation probe (rad).
pub const PROBE_RAD: f64 = 0.1;
/// A relation-relevant probe must move x by more than this.
pub const OBSERVABLE: f64 = 1e-6;

/// One row of Table III.
#[derive(Clone, Debug, Serialize)]
pub struct InvarianceRow {
    /// Form name.
    pub form: String,
    /// Configurations evaluated.
    pub configurations: usize,
    /// Max finite null response over all preserved-freedom probes.
    pub i_max: f64,
    /// Max differential null response max(|J v|, vᵀJᵀMJv).
    pub n_max: f64,
    /// Max |FD − J| (step 1e-5), both operands.
    pub e_fd_max: f64,
    /// Max |FD of J·V − h| (step 1e-5).
    pub e_curvature_max: f64,
    /// Smallest and largest measured rank.
    pub rank: (usize, usize),
    /// Registered rank.
    pub registered: usize,
    /// Smallest response to a relation-relevant probe.
    pub observable_min: f64,
    /// All thresholds met.
    pub pass: bool,
}

fn eval(
    form: &dyn DynForm,
    s: &AnyPrimitive,
    r: &AnyPrimitive,
    z: Sign,
    p: &[f64],
    vs: &Twist,
    vr: &Twist,
) -> DynEvaluation {
    form.evaluate(s, r, z, p, vs, vr)
        .expect("sampled operands have the form's kinds")
}

fn diff_inf(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn jv(rows: &[[f64; 6]], v: &Twist) -> Vec<f64> {
    rows.iter()
        .map(|r| (0..6).map(|k| r[k] * v[k]).sum())
        .collect()
}

/// Chooses the branch with the smaller initial residual, as grounding does.
pub fn ground_branch(form: &dyn DynForm, s: &AnyPrimitive, r: &AnyPrimitive, p: &[f64]) -> Sign {
    runtime::ground::smaller_branch(form, s, r, p)
        .expect("generic configurations have finite residuals")
}

/// Default parameter values (U empty).
pub fn default_params(form: &dyn DynForm) -> Vec<f64> {
    form.info()
        .params
        .iter()
        .map(|p| p.default.unwrap_or(0.05))
        .collect()
}

/// One configuration of a form: subject, reference and parameter values.
pub type Configuration = (AnyPrimitive, AnyPrimitive, Vec<f64>);

/// Evaluates one form at `configurations` seeded generic configurations.
pub fn evaluate_form(form: &dyn DynForm, seed: u64, configurations: usize) -> InvarianceRow {
    let info = form.info();
    let mut rng = Sampler::new(seed);
    let generic: Vec<Configuration> = (0..configurations)
        .map(|_| {
            let s = AnyPrimitive::from_coefficients(info.subject, &rng.primitive(info.subject))
                .expect("valid sample");
            let r = AnyPrimitive::from_coefficients(info.reference, &rng.primitive(info.reference))
                .expect("valid sample");
            (s, r, default_params(form))
        })
        .collect();
    evaluate_at(form, &generic, &mut rng)
}

/// Evaluates one form at given configurations (e.g. recorded in executions); `rng` draws the
/// metrics and twists of the differential checks.
pub fn evaluate_at(
    form: &dyn DynForm,
    configurations: &[Configuration],
    rng: &mut Sampler,
) -> InvarianceRow {
    let info = form.info();
    let (mut i_max, mut n_max, mut e_fd, mut e_h) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut rank_lo, mut rank_hi) = (usize::MAX, 0);
    let mut observable_min = f64::INFINITY;
    let zero = Twist::zeros();
    for (s, r, p) in configurations {
        let (s, r, p) = (s.clone(), r.clone(), p.clone());
        let z = ground_branch(form, &s, &r, &p);
        let e = eval(form, &s, &r, z, &p, &zero, &zero);
        let m = info.dim;
        let js = &e.jac_subject[..m];
        let jr = &e.jac_reference[..m];
        // Finite null response.
        for g in info.preserved {
            for motion in probe_motions(g, &s, &r, PROBE_M, PROBE_RAD) {
                let moved = eval(form, &s.transformed(&motion), &r, z, &p, &zero, &zero);
                i_max = i_max.max(diff_inf(moved.value(), e.value()));
            }
            // Differential null response with a generic positive-definite metric.
            let a = DMatrix::from_fn(m, m, |_, _| rng.uniform(-1.0, 1.0));
            let metric = &a * a.transpose() + DMatrix::identity(m, m);
            for v in null_twists(g, &s, &r) {
                let jv = DVector::from_vec(jv(js, &v));
                n_max = n_max
                    .max(jv.amax())
                    .max((jv.transpose() * &metric * &jv)[0]);
            }
        }
        // Finite differences of x against both Jacobians.
        for (side, rows) in [(0, js), (1, jr)] {
            for k in 0..6 {
                let mut t = Twist::zeros();
                t[k] = 1.0;
                let at = |h: f64| {
                    let (ss, rr) = if side == 0 {
                        (s.transformed(&local_motion(s.anchor(), &t, h)), r.clone())
                    } else {
                        (s.clone(), r.transformed(&local_motion(r.anchor(), &t, h)))
                    };
                    eval(form, &ss, &rr, z, &p, &zero, &zero).value().to_vec()
                };
                let (plus, minus) = (at(FD_STEP), at(-FD_STEP));
                for i in 0..m {
                    let fd = (plus[i] - minus[i]) / (2.0 * FD_STEP);
                    e_fd = e_fd.max((fd - rows[i][k]).abs());
                }
            }
        }
        // Finite differences of J·V along the twist curve against the curvature h.
        let (vs, vr) = (Twist::from(rng.twist()), Twist::from(rng.twist()));
        let h = eval(form, &s, &r, z, &p, &vs, &vr).curvature;
        let rate = |t: f64| {
            let ss = s.transformed(&local_motion(s.anchor(), &vs, t));
            let rr = r.transformed(&local_motion(r.anchor(), &vr, t));
            let e = eval(form, &ss, &rr, z, &p, &zero, &zero);
            let (a, b) = (jv(&e.jac_subject[..m], &vs), jv(&e.jac_reference[..m], &vr));
            a.iter().zip(&b).map(|(x, y)| x + y).collect::<Vec<f64>>()
        };
        let (plus, minus) = (rate(FD_STEP), rate(-FD_STEP));
        for i in 0..m {
            e_h = e_h.max(((plus[i] - minus[i]) / (2.0 * FD_STEP) - h[i]).abs());
        }
        // Numerical rank and observability of the relevant directions.
        let j = DMatrix::from_fn(m.max(6), 6, |i, k| if i < m { js[i][k] } else { 0.0 });
        let svd = j.svd(false, true);
        let vt = svd.v_t.expect("requested");
        let rank = svd
            .singular_values
            .iter()
            .filter(|&&x| x > RANK_CUTOFF)
            .count();
        rank_lo = rank_lo.min(rank);
        rank_hi = rank_hi.max(rank);
        for (i, sigma) in svd.singular_values.iter().enumerate() {
            if *sigma > RANK_CUTOFF {
                let v = Twist::from_iterator(vt.row(i).iter().copied());
                let moved = eval(
                    form,
                    &s.transformed(&local_motion(s.anchor(), &v, PROBE_M)),
                    &r,
                    z,
                    &p,
                    &zero,
                    &zero,
                );
                observable_min = observable_min.min(diff_inf(moved.value(), e.value()));
            }
        }
    }
    let pass = i_max <= NULL_THRESHOLD
        && n_max <= NULL_THRESHOLD
        && e_fd <= FD_THRESHOLD
        && e_h <= FD_THRESHOLD
        && rank_lo == info.rank
        && rank_hi == info.rank
        && observable_min > OBSERVABLE;
    InvarianceRow {
        form: info.name.to_string(),
        configurations: configurations.len(),
        i_max,
        n_max,
        e_fd_max: e_fd,
        e_curvature_max: e_h,
        rank: (rank_lo, rank_hi),
        registered: info.rank,
        observable_min,
        pass,
    }
}

/// Table III for the given forms.
pub fn run(forms: &[&'static dyn DynForm], seed: u64, configurations: usize) -> Vec<InvarianceRow> {
    forms
        .iter()
        .enumerate()
        .map(|(i, f)| evaluate_form(*f, seed.wrapping_add(i as u64), configurations))
        .collect()
}

pub use runtime::configuration_log::Recorded;

/// Every `configurations.json` below `dir`, in path order.
pub fn recorded_in(dir: &std::path::Path) -> Result<Vec<Recorded>, String> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries =
            std::fs::read_dir(&d).map_err(|e| format!("cannot read {}: {e}", d.display()))?;
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().is_some_and(|n| n == "configurations.json") {
                files.push(path);
            }
        }
    }
    files.sort();
    let mut all = Vec::new();
    for f in files {
        let text =
            std::fs::read_to_string(&f).map_err(|e| format!("cannot read {}: {e}", f.display()))?;
        let mut some: Vec<Recorded> =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", f.display()))?;
        all.append(&mut some);
    }
    Ok(all)
}

/// Table III from executions: per form, up to `per_form` recorded configurations spread
/// evenly over those available. Forms no execution used are left out.
pub fn from_runs(
    forms: &[&'static dyn DynForm],
    recorded: &[Recorded],
    per_form: usize,
    seed: u64,
) -> Result<Vec<InvarianceRow>, String> {
    let mut rows = Vec::new();
    for (i, form) in forms.iter().enumerate() {
        let info = form.info();
        let mine: Vec<&Recorded> = recorded.iter().filter(|r| r.form == info.name).collect();
        if mine.is_empty() {
            continue;
        }
        let take = per_form.min(mine.len()).max(1);
        let mut configurations = Vec::with_capacity(take);
        for k in 0..take {
            let r = mine[k * mine.len() / take];
            let s = AnyPrimitive::from_coefficients(info.subject, &r.subject)
                .map_err(|e| format!("{} at {} s: subject: {e}", r.relation, r.time))?;
            let rr = AnyPrimitive::from_coefficients(info.reference, &r.reference)
                .map_err(|e| format!("{} at {} s: reference: {e}", r.relation, r.time))?;
            configurations.push((s, rr, r.params.clone()));
        }
        rows.push(evaluate_at(
            *form,
            &configurations,
            &mut Sampler::new(seed.wrapping_add(i as u64)),
        ));
    }
    Ok(rows)
}
