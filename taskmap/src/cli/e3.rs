//! `taskmap e3`: the paper's E3, prompt-conditioned relation selection — the nut insertion
//! with the release after entry (N0) against after seating (N1), one compiler and registry.

use std::process::ExitCode;

use clap::Args;

use super::{Format, UsageError, print_json};
use crate::table::render;

/// `taskmap e3`.
#[derive(Args, Debug)]
pub struct E3Args {
    /// Seed of the objects' initial poses (both runs).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write both runs' reports and videos under DIR/N0 and DIR/N1.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    #[command(flatten)]
    timestep: super::TimestepArg,
    #[command(flatten)]
    robot: super::RobotArg,
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

fn mm(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2} mm")
    } else {
        "—".into()
    }
}

pub(crate) fn e3_command(args: E3Args) -> Result<ExitCode, UsageError> {
    let root = super::repository();
    let comparison = experiments::e3::compare(
        &root,
        args.seed,
        (args.timestep.step, &args.robot.name),
        args.out.as_deref(),
    );
    let failed: Vec<&experiments::e3::Execution> = comparison
        .executions
        .iter()
        .filter(|e| e.error.is_some())
        .collect();
    if args.format == Format::Json {
        print_json(&comparison);
    } else {
        println!(
            "E3: prompt-conditioned relation selection in `{}` (seed {}), one compiler and registry",
            experiments::e3::SCENE,
            comparison.seed
        );
        for e in &comparison.executions {
            println!("{}: \"{}\" ({})", e.name, e.prompt, e.topology);
            if let Some(why) = &e.error {
                println!("  could not run: {why}");
            }
        }
        println!("relations only in N1: {}", comparison.only_in_n1.join(", "));
        if !comparison.only_in_n0.is_empty() {
            println!("relations only in N0: {}", comparison.only_in_n0.join(", "));
        }
        let names: Vec<String> = {
            let mut names: Vec<String> = Vec::new();
            for e in comparison.executions.iter().rev() {
                for p in &e.phases {
                    if !names.contains(&p.name) {
                        names.push(p.name.clone());
                    }
                }
            }
            let order = |n: &String| {
                comparison.executions[1]
                    .phases
                    .iter()
                    .position(|p| &p.name == n)
                    .unwrap_or(usize::MAX)
            };
            names.sort_by_key(order);
            names
        };
        let cell = |e: &experiments::e3::Execution, name: &str| {
            e.phases.iter().find(|p| p.name == name).map_or_else(
                || "—".to_string(),
                |p| {
                    format!(
                        "{:.2}–{} s [{}]",
                        p.start,
                        p.end.map_or("…".into(), |t| format!("{t:.2}")),
                        p.active.join(", ")
                    )
                },
            )
        };
        let rows: Vec<Vec<String>> = names
            .iter()
            .map(|n| {
                let mut row = vec![n.clone()];
                row.extend(comparison.executions.iter().map(|e| cell(e, n)));
                row
            })
            .collect();
        println!(
            "{}",
            render(
                &["phase", "N0 boundaries [active]", "N1 boundaries [active]"],
                &rows
            )
        );
        for e in &comparison.executions {
            match &e.release {
                Some((after, issued, acknowledged)) => println!(
                    "{}: releases after `{after}` at {issued:.2} s (fingers open at {}), nut bottom {} above the seat; at the end {} above it, bore tilted {:.1}° from the peg axis; every phase completed: {}",
                    e.name,
                    acknowledged.map_or("—".into(), |t| format!("{t:.2} s")),
                    mm(e.height_at_release),
                    mm(e.final_height),
                    e.final_tilt,
                    if e.completed { "yes" } else { "no" }
                ),
                None => println!("{}: never released", e.name),
            }
            match e.reasons.first() {
                None if e.success => println!("{}: verdict SUCCESS", e.name),
                None => println!("{}: verdict FAILED", e.name),
                Some(why) => println!("{}: verdict FAILED: {why}", e.name),
            }
        }
    }
    Ok(if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
