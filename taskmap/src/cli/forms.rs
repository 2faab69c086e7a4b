//! `taskmap forms`: the registered forms (list, show, eval) and forms not yet built (`check`,
//! `eval --file`), which run the DSL pipeline at run time and evaluate through the reference
//! evaluator.

use std::process::ExitCode;

use clap::Subcommand;
use relations::dynamic::DynForm;
use relations::primitive::{AnyPrimitive, PrimitiveJson};
use relations::registry;
use relations::{Sign, Twist};
use serde_json::json;

use super::{Format, UsageError, print_json, usage};
use crate::table::render;

#[derive(Subcommand, Debug)]
pub(crate) enum FormsCommand {
    /// Name, inputs, output dimension, rank and preserved freedoms of every form.
    List {
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// A form's DSL source and the op counts of its generated code.
    Show { name: String },
    /// Evaluates a form on two primitives given as JSON and prints JSON. The Jacobians are
    /// derivatives under rigid motion of each whole primitive (a circle's `start` turns with
    /// it), so forms that measure an angle from a circle's start need the start given.
    Eval {
        /// A registered form; or, with `--file`, omit it.
        #[arg(required_unless_present = "file")]
        name: Option<String>,
        /// Evaluate a `.rel` file instead, compiled now and evaluated by the reference
        /// evaluator (nothing is rebuilt).
        #[arg(long, conflicts_with = "name")]
        file: Option<std::path::PathBuf>,
        /// Subject primitive, e.g. '{"line":{"point":[0,0,0],"direction":[0,0,1]}}'.
        #[arg(long)]
        subject: String,
        /// Reference primitive.
        #[arg(long)]
        reference: String,
        /// Branch sign: `auto` picks the one with the smaller residual.
        #[arg(long, default_value = "auto")]
        branch: String,
        /// Parameter from U, e.g. `gap=5mm` or `target=90deg` (SI without a unit).
        #[arg(long = "param")]
        params: Vec<String>,
    },
    /// Runs the DSL pipeline on a `.rel` file now, without rebuilding: its diagnostics, or its
    /// rank proof, registrations (checked against the built registry), behaviour, and the
    /// reference evaluator's E2 invariance and finite differences on seeded configurations.
    /// Exit 1 when the file does not compile or a check fails.
    Check {
        /// The `.rel` file.
        file: std::path::PathBuf,
        /// Seed of the configurations.
        #[arg(long, default_value_t = 2026)]
        seed: u64,
        /// Configurations to evaluate.
        #[arg(long, default_value_t = 8)]
        configurations: usize,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

pub(crate) fn forms(command: FormsCommand) -> Result<ExitCode, UsageError> {
    match command {
        FormsCommand::List { format } => {
            let infos: Vec<_> = registry::forms().iter().map(|f| f.info()).collect();
            if format == Format::Json {
                let list: Vec<_> = infos
                    .iter()
                    .map(|i| {
                        json!({
                            "name": i.name,
                            "subject": i.subject.name(),
                            "reference": i.reference.name(),
                            "m": i.dim,
                            "rank": i.rank,
                            "senses": i.senses.iter().map(|s| s.name()).collect::<Vec<_>>(),
                            "branch": i.branch,
                            "params": i.params.iter().map(|p| json!({"name": p.name, "quantity": p.quantity, "default": p.default})).collect::<Vec<_>>(),
                            "preserves": i.preserved.iter().map(|g| g.text).collect::<Vec<_>>(),
                            "base": i.base,
                            "registrations": i.registrations.iter().map(|r| json!({
                                "type": r.relation.name(),
                                "mode": r.mode,
                                "params": r.params.iter().map(|p| json!({"name": p.name, "quantity": p.quantity, "default": p.default})).collect::<Vec<_>>(),
                            })).collect::<Vec<_>>(),
                            "behaviour": {
                                "drives": i.behaviour.drives,
                                "capture": i.behaviour.capture.text(),
                                "progress": i.behaviour.progress,
                            },
                        })
                    })
                    .collect();
                print_json(&list);
            } else {
                let body: Vec<Vec<String>> = infos
                    .iter()
                    .map(|i| {
                        let preserved = if i.preserved.is_empty() {
                            "nothing".to_string()
                        } else {
                            i.preserved
                                .iter()
                                .map(|g| g.text)
                                .collect::<Vec<_>>()
                                .join(", ")
                        };
                        let serves: Vec<String> = i
                            .registrations
                            .iter()
                            .map(|r| match r.mode {
                                Some(m) => format!("{} ({m})", r.relation.abbreviation()),
                                None => r.relation.abbreviation().to_string(),
                            })
                            .collect();
                        vec![
                            i.name.into(),
                            format!("{}–{}", i.subject.name(), i.reference.name()),
                            i.dim.to_string(),
                            i.rank.to_string(),
                            preserved,
                            if serves.is_empty() {
                                "—".into()
                            } else {
                                serves.join(", ")
                            },
                        ]
                    })
                    .collect();
                out!(
                    "{}",
                    render(
                        &[
                            "form",
                            "inputs",
                            "m",
                            "rank",
                            "preserved freedoms",
                            "registered for"
                        ],
                        &body
                    )
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        FormsCommand::Show { name } => {
            let form = registered(&name)?;
            let i = form.info();
            out!("{}", i.source.trim_end());
            out!();
            for (what, c) in [
                ("eval", i.ops.eval),
                ("jac_subject + jac_reference", i.ops.jacobians),
                ("curvature", i.ops.curvature),
                ("evaluate (all, shared)", i.ops.evaluate),
            ] {
                out!(
                    "{what:<28} {:>5} ops  ({} add, {} mul, {} div/sqrt, {} trig)",
                    c.total(),
                    c.add,
                    c.mul,
                    c.div_sqrt,
                    c.trig
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        FormsCommand::Eval {
            name,
            file,
            subject,
            reference,
            branch,
            params,
        } => {
            let interpreted;
            let form: &dyn DynForm = match (&name, &file) {
                (_, Some(path)) => {
                    interpreted = match super::check::load(path)? {
                        Ok(f) => f,
                        Err(rendered) => return usage(rendered),
                    };
                    &interpreted
                }
                (Some(name), None) => registered(name)?,
                (None, None) => return usage("name a form or give --file"),
            };
            eval(form, &subject, &reference, &branch, &params)
        }
        FormsCommand::Check {
            file,
            seed,
            configurations,
            format,
        } => super::check::check(&file, seed, configurations, format),
    }
}

fn parse_param(
    form: &dyn DynForm,
    text: &str,
    values: &mut [Option<f64>],
) -> Result<(), UsageError> {
    let info = form.info();
    let Some((key, value)) = text.split_once('=') else {
        return usage(format!("--param `{text}` is not of the form name=value"));
    };
    let Some(index) = info.params.iter().position(|p| p.name == key) else {
        let names: Vec<_> = info.params.iter().map(|p| p.name).collect();
        return usage(format!(
            "{} has no parameter `{key}` (parameters: {})",
            info.name,
            if names.is_empty() {
                "none".into()
            } else {
                names.join(", ")
            }
        ));
    };
    let value = value.trim();
    let split = value
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(value.len());
    let (number, unit) = value.split_at(split);
    let Ok(number) = number.trim().parse::<f64>() else {
        return usage(format!("--param {key}: `{value}` is not a number"));
    };
    let quantity = info.params[index].quantity;
    let factor = match (quantity, unit.trim()) {
        (_, "") => 1.0,
        ("length", "m") => 1.0,
        ("length", "cm") => 1e-2,
        ("length", "mm") => 1e-3,
        ("angle", "rad") => 1.0,
        ("angle", "deg") => std::f64::consts::PI / 180.0,
        (q, u) => return usage(format!("--param {key}: `{u}` is not a unit of {q}")),
    };
    let si = number * factor;
    if !si.is_finite() {
        return usage(format!("--param {key}: value is not finite"));
    }
    values[index] = Some(si);
    Ok(())
}

fn registered(name: &str) -> Result<&'static dyn DynForm, UsageError> {
    registry::form(name).map_or_else(
        || {
            usage(format!(
                "no form named `{name}`; `taskmap forms list` shows them"
            ))
        },
        Ok,
    )
}

/// An operand from JSON, refused when it leaves out a feature the form reads.
fn operand(form: &dyn DynForm, side: usize, text: &str) -> Result<AnyPrimitive, UsageError> {
    let info = form.info();
    let (flag, want) = [("--subject", info.subject), ("--reference", info.reference)][side];
    let json: PrimitiveJson = serde_json::from_str(text)
        .or_else(|e| usage(format!("{flag}: invalid primitive JSON: {e}")))?;
    let p = json.build().or_else(|e| usage(format!("{flag}: {e}")))?;
    if p.kind() != want {
        return usage(format!(
            "{} takes a {want} {}, got a {}",
            info.name,
            &flag[2..],
            p.kind()
        ));
    }
    if matches!(json, PrimitiveJson::Circle { start: None, .. })
        && info.features[side].contains(&"start")
    {
        return usage(format!(
            "{flag}: {} measures its angle from the circle's `start`: give `start`. The \
             Jacobians differentiate the circle moved rigidly, start and all, so a start \
             chosen afresh from world x at each evaluation would not be the circle's",
            info.name
        ));
    }
    Ok(p)
}

fn eval(
    form: &dyn DynForm,
    subject: &str,
    reference: &str,
    branch: &str,
    params: &[String],
) -> Result<ExitCode, UsageError> {
    let info = form.info();
    let name = info.name;
    let s = operand(form, 0, subject)?;
    let r = operand(form, 1, reference)?;
    let mut values: Vec<Option<f64>> = info.params.iter().map(|p| p.default).collect();
    for text in params {
        parse_param(form, text, &mut values)?;
    }
    let values: Vec<f64> = match values
        .iter()
        .zip(info.params)
        .map(|(v, p)| v.ok_or(p.name))
        .collect::<Result<_, _>>()
    {
        Ok(v) => v,
        Err(missing) => return usage(format!("{name} needs --param {missing}=…")),
    };
    let z = match branch {
        "auto" => runtime::ground::smaller_branch(form, &s, &r, &values).or_else(|e| match e {
            runtime::ground::BranchError::Form(e) => usage(e.to_string()),
            runtime::ground::BranchError::NotFinite => usage(format!(
                "{name}: the residual is not finite for these operands"
            )),
        })?,
        "+1" | "1" | "+" => Sign::Plus,
        "-1" | "-" => Sign::Minus,
        other => return usage(format!("--branch must be auto, +1 or -1, not `{other}`")),
    };
    let e = form
        .evaluate(&s, &r, z, &values, &Twist::zeros(), &Twist::zeros())
        .or_else(|e| usage(e.to_string()))?;
    let m = e.dim;
    let rank = relations_dsl::proof::rank(&e.jac_subject[..m], 1e-8);
    let mut complete = serde_json::Map::new();
    for &sense in info.senses {
        let done = form
            .complete(e.value(), &values, sense)
            .or_else(|e| usage(e.to_string()))?;
        complete.insert(sense.name().into(), json!(done));
    }
    print_json(&json!({
        "form": name,
        "branch": z.value(),
        "x": e.value(),
        "labels": info.labels,
        "jac_subject": &e.jac_subject[..m],
        "jac_reference": &e.jac_reference[..m],
        "rank": rank,
        "registered_rank": info.rank,
        "complete": complete,
    }));
    Ok(ExitCode::SUCCESS)
}
