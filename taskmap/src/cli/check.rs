//! `taskmap forms check FILE.rel`: the loop of writing a form is check, then build. The file
//! goes through the DSL pipeline now (the same one the macro runs), and the result is evaluated
//! by the reference evaluator, so nothing is rebuilt.

use std::path::Path;
use std::process::ExitCode;

use relations::dynamic::DynForm;
use relations::primitive::AnyPrimitive;
use relations::registry::{self, REGISTRY};
use relations::{Sense, Sign, Twist};
use relations_dsl::library::Library;
use relations_dsl::sample::Sampler;
use serde::Serialize;

use relations::interpreted::Interpreted;

use super::{Format, UsageError, print_json, usage};
use experiments::e2::invariance::{self, InvarianceRow};

/// One registration and how it stands against the other forms.
#[derive(Serialize)]
struct Claim {
    signature: String,
    /// `new`, `as built`, or the form that already claims it.
    standing: String,
    ok: bool,
}

/// Agreement of the file with the built form of the same name.
#[derive(Serialize)]
struct Agreement {
    max_difference: f64,
    same_rank: bool,
    same_verdicts: bool,
    ok: bool,
}

#[derive(Serialize)]
struct Report {
    form: String,
    subject: String,
    reference: String,
    m: usize,
    base: Option<String>,
    rank: usize,
    preserves: Vec<String>,
    registrations: Vec<Claim>,
    drives: bool,
    capture: String,
    progress: Option<usize>,
    invariance: InvarianceRow,
    built: Option<Agreement>,
    ok: bool,
}

pub(crate) fn check(
    path: &Path,
    seed: u64,
    configurations: usize,
    format: Format,
) -> Result<ExitCode, UsageError> {
    let form = match load(path)? {
        Ok(f) => f,
        Err(rendered) => {
            eprintln!("{rendered}");
            return Ok(ExitCode::FAILURE);
        }
    };
    let info = form.info();
    let registrations = claims(&form, path);
    let invariance = invariance::evaluate_form(&form, seed, configurations.max(1));
    let built = registry::form(info.name).map(|b| agreement(&form, b, seed, configurations));
    let ok = invariance.pass
        && registrations.iter().all(|c| c.ok)
        && built.as_ref().is_none_or(|a| a.ok);
    let report = Report {
        form: info.name.into(),
        subject: info.subject.name().into(),
        reference: info.reference.name().into(),
        m: info.dim,
        base: info.base.map(str::to_string),
        rank: info.rank,
        preserves: info.preserved.iter().map(|g| g.text.to_string()).collect(),
        registrations,
        drives: info.behaviour.drives,
        capture: info.behaviour.capture.text().into(),
        progress: info.behaviour.progress,
        invariance,
        built,
        ok,
    };
    if format == Format::Json {
        print_json(&report);
    } else {
        print_text(&report);
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// Each registration against the forms beside the file and the built registry: a signature
/// another form claims is a conflict, as the folder macro would report it.
fn claims(form: &dyn DynForm, path: &Path) -> Vec<Claim> {
    let info = form.info();
    let siblings = path
        .parent()
        .and_then(|d| Library::load(d).ok())
        .unwrap_or_default();
    info.registrations
        .iter()
        .map(|r| {
            let same = |relation, subject, reference, mode: Option<&str>| {
                relation == r.relation
                    && subject == info.subject
                    && reference == info.reference
                    && mode == r.mode
            };
            let beside = siblings.entries.iter().find_map(|e| {
                let c = e.result.as_ref().ok()?;
                let claims = c.ir.registrations.iter().any(|o| {
                    same(
                        o.relation,
                        c.ir.subject.1,
                        c.ir.reference.1,
                        o.mode.as_deref(),
                    )
                });
                (claims && c.ir.name != info.name).then(|| format!("`{}.rel` beside it", e.name))
            });
            let built = REGISTRY
                .iter()
                .find(|row| same(row.relation, row.subject, row.reference, row.mode));
            let (standing, ok) = match (beside, built) {
                (Some(other), _) => (format!("conflict: claimed by {other}"), false),
                (None, Some(row)) if row.form.info().name != info.name => (
                    format!("conflict: claimed by built form `{}`", row.form.info().name),
                    false,
                ),
                (None, Some(_)) => ("as built".into(), true),
                (None, None) => ("new".into(), true),
            };
            let mut signature = format!(
                "{} {}–{}",
                r.relation.name(),
                info.subject.name(),
                info.reference.name()
            );
            if let Some(m) = r.mode {
                signature.push_str(&format!(" mode {m}"));
            }
            Claim {
                signature,
                standing,
                ok,
            }
        })
        .collect()
}

/// The file (reference evaluator) against the built form (generated code) on seeded generic
/// configurations and twists: values, Jacobians, curvature, rank and predicate verdicts.
fn agreement(file: &dyn DynForm, built: &dyn DynForm, seed: u64, n: usize) -> Agreement {
    let (fi, bi) = (file.info(), built.info());
    let same_rank = fi.rank == bi.rank;
    // The two cannot be compared: operands, dimension or parameters differ.
    let incomparable = Agreement {
        max_difference: f64::INFINITY,
        same_rank,
        same_verdicts: false,
        ok: false,
    };
    if (fi.subject, fi.reference, fi.dim, fi.params.len())
        != (bi.subject, bi.reference, bi.dim, bi.params.len())
    {
        return incomparable;
    }
    let mut rng = Sampler::new(seed);
    let (mut worst, mut verdicts) = (0f64, true);
    for _ in 0..n.max(1) {
        let s = AnyPrimitive::from_coefficients(fi.subject, &rng.primitive(fi.subject));
        let r = AnyPrimitive::from_coefficients(fi.reference, &rng.primitive(fi.reference));
        let (Ok(s), Ok(r)) = (s, r) else { continue };
        let p = invariance::default_params(built);
        let (vs, vr) = (Twist::from(rng.twist()), Twist::from(rng.twist()));
        for z in Sign::BOTH {
            let (Ok(a), Ok(b)) = (
                file.evaluate(&s, &r, z, &p, &vs, &vr),
                built.evaluate(&s, &r, z, &p, &vs, &vr),
            ) else {
                return incomparable;
            };
            let rows = |e: &relations::dynamic::DynEvaluation| {
                let m = e.dim;
                let mut all = e.value[..m].to_vec();
                all.extend(e.curvature[..m].iter());
                all.extend(e.jac_subject[..m].iter().flatten());
                all.extend(e.jac_reference[..m].iter().flatten());
                all
            };
            for (x, y) in rows(&a).iter().zip(rows(&b)) {
                worst = worst.max((x - y).abs() / (1.0 + y.abs()));
            }
            for &sense in [Sense::Equality, Sense::Inequality].iter() {
                verdicts &= file.complete(b.value(), &p, sense).ok()
                    == built.complete(b.value(), &p, sense).ok();
            }
        }
    }
    Agreement {
        max_difference: worst,
        same_rank,
        same_verdicts: verdicts,
        ok: worst < 1e-9 && same_rank && verdicts,
    }
}

fn print_text(r: &Report) {
    let mark = |ok: bool| if ok { "ok" } else { "FAILED" };
    out!(
        "form {} ({}–{}), m = {}{}",
        r.form,
        r.subject,
        r.reference,
        r.m,
        r.base
            .as_ref()
            .map_or(String::new(), |b| format!(", the map of `{b}`"))
    );
    out!(
        "  proof: rank {} on {} generic configurations; null: {}",
        r.rank,
        relations_dsl::proof::SAMPLES,
        if r.preserves.is_empty() {
            "nothing preserved".into()
        } else {
            r.preserves.join(", ")
        }
    );
    if r.registrations.is_empty() {
        out!("  registered for: nothing (the registry will not retrieve it)");
    }
    for c in &r.registrations {
        out!(
            "  registered for {}: {} [{}]",
            c.signature,
            c.standing,
            mark(c.ok)
        );
    }
    out!(
        "  behaviour: {}; captures {}; progress {}",
        if r.drives { "drives" } else { "monitors" },
        r.capture,
        r.progress.map_or("—".into(), |i| format!("x[{i}]"))
    );
    let e = &r.invariance;
    out!(
        "  reference evaluator, {} configurations: I_max {:.1e}, N_max {:.1e}, E_FD {:.1e}, E_h {:.1e}, rank {}–{} (registered {}) [{}]",
        e.configurations,
        e.i_max,
        e.n_max,
        e.e_fd_max,
        e.e_curvature_max,
        e.rank.0,
        e.rank.1,
        e.registered,
        mark(e.pass)
    );
    if let Some(a) = &r.built {
        out!(
            "  built form `{}`: max relative difference {:.1e}, same rank {}, same verdicts {} [{}]",
            r.form,
            a.max_difference,
            a.same_rank,
            a.same_verdicts,
            mark(a.ok)
        );
    }
    out!("{}", if r.ok { "check passed" } else { "check FAILED" });
}

/// Compiles a `.rel` file now: `Ok(Err(rendered diagnostics))` when it does not compile.
/// A derived form's base is the file `BASE.rel` beside it, or else the built form.
pub(crate) fn load(path: &std::path::Path) -> Result<Result<Interpreted, String>, UsageError> {
    let source = std::fs::read_to_string(path)
        .or_else(|e| usage(format!("cannot read `{}`: {e}", path.display())))?;
    let dir = path.parent();
    let bases = |base: &str| {
        let beside = dir.map(|d| d.join(format!("{base}.rel")));
        if beside.as_ref().is_some_and(|p| p.exists()) {
            return relations_dsl::library::sibling(dir, base);
        }
        let built = registry::form(base).ok_or_else(|| {
            format!("there is no `{base}.rel` beside the file and no built form `{base}`")
        })?;
        registry::compile_source(built.info().source).map_err(|e| e.to_string())
    };
    Ok(match relations_dsl::compile_with(&source, &bases) {
        Ok(compiled) => Interpreted::new(compiled, &source),
        Err(d) => Err(d.render(&path.display().to_string(), &source)),
    })
}
