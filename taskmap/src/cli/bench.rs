//! `taskmap bench`: the generated forms against the reference evaluator, one control step,
//! and the simulation's speed.

use std::process::ExitCode;

use clap::Subcommand;
use serde_json::json;

use super::{Format, UsageError, print_json, usage};
use crate::table::render;

/// `taskmap bench` commands.
#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Simulated seconds per wall second of the stacking run (rendering off), by part.
    Sim {
        #[command(flatten)]
        timestep: super::TimestepArg,
        #[command(flatten)]
        robot: super::RobotArg,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// One control step for 1, 5, 10 and 20 relation leaves, on the robot's chain as read
    /// from its compiled model.
    Step {
        /// Fewer, shorter batches.
        #[arg(long)]
        quick: bool,
        #[command(flatten)]
        robot: super::RobotArg,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Generated code vs reference evaluator vs finite differences, per form.
    Forms {
        /// Fewer, shorter batches.
        #[arg(long)]
        quick: bool,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

/// `taskmap bench …`.
pub(super) fn command(command: BenchCommand) -> Result<ExitCode, UsageError> {
    match command {
        BenchCommand::Sim {
            timestep,
            robot,
            format,
        } => sim((timestep.step, &robot.name), format),
        BenchCommand::Step {
            quick,
            robot,
            format,
        } => step(quick, &robot.name, format),
        BenchCommand::Forms { quick, format } => forms(quick, format),
    }
}

fn sim(machine: (sim::session::Timestep, &str), format: Format) -> Result<ExitCode, UsageError> {
    let runs = experiments::bench_sim::stacking(&super::repository(), machine).or_else(usage)?;
    if format == Format::Json {
        let rows: Vec<_> = runs
            .iter()
            .map(|b| {
                json!({
                    "collision": b.collision,
                    "timestep_s": b.timestep_s,
                    "simulated_s": b.simulated_s,
                    "wall_s": b.wall_s,
                    "real_time_factor": b.real_time_factor,
                    "share": {"physics": b.physics, "control": b.control, "logging": b.logging, "other": b.other},
                    "steps": b.steps,
                    "stepping_s": b.stepping_s,
                    "bare_mj_step_s": b.bare_s,
                    "bare_real_time_factor": b.bare_real_time_factor,
                    "overhead_over_bare": b.overhead,
                    "physics_over_bare": b.physics_over_bare,
                    "overheads_over_bare": b.overheads,
                    "median_overhead_over_bare": b.median_overhead,
                    "mujoco": b.mujoco,
                    "success": b.success,
                })
            })
            .collect();
        print_json(&rows);
        return Ok(ExitCode::SUCCESS);
    }
    for b in &runs {
        out!(
            "stacking, rendering off, {} collision, {} ms step: {:.2} s simulated in {:.3} s wall = {:.0}x real time (target ≥ 100x); {}",
            b.collision,
            b.timestep_s * 1e3,
            b.simulated_s,
            b.wall_s,
            b.real_time_factor,
            if b.success { "success" } else { "FAILED" }
        );
        out!(
            "  physics {:.0} %, control {:.0} %, logging {:.0} %, other {:.0} %",
            100.0 * b.physics,
            100.0 * b.control,
            100.0 * b.logging,
            100.0 * b.other
        );
        out!(
            "  the same {} steps as bare mj_step (the run's commands replayed, same model and start): {:.3} s = {:.0}x real time, {:.2} µs a step; the run's stepping took {:.3} s, {:+.0} % over bare, of which {:+.0} % is mj_step itself running slower between control steps than alone",
            b.steps,
            b.bare_s,
            b.bare_real_time_factor,
            1e6 * b.bare_s / b.steps.max(1) as f64,
            b.stepping_s,
            100.0 * b.overhead,
            100.0 * b.physics_over_bare
        );
        let (lo, hi) = (
            b.overheads.first().copied().unwrap_or(b.overhead),
            b.overheads.last().copied().unwrap_or(b.overhead),
        );
        out!(
            "  overhead over bare, each of the {} timed runs against its own replay: median {:+.1} % (from {:+.1} to {:+.1} %; target ≤ 15 %)",
            b.overheads.len(),
            100.0 * b.median_overhead,
            100.0 * lo,
            100.0 * hi
        );
        let m = &b.mujoco;
        let step = m.seconds("step").max(f64::MIN_POSITIVE);
        let share = |part: &str| 100.0 * m.seconds(part) / step;
        out!(
            "  MuJoCo's timers over a profiled replay (timing adds its own cost): {:.2} µs per mj_step; collision {:.0} % (broad {:.0} %, narrow {:.0} %), constraint {:.0} %, kinematics {:.0} %, inertia {:.0} %, velocity {:.0} %, advance {:.0} %; {:.1} contacts, {:.1} solver iterations per step",
            1e6 * step / b.steps.max(1) as f64,
            share("pos_collision"),
            share("col_broad"),
            share("col_narrow"),
            share("constraint"),
            share("pos_kinematics"),
            share("pos_inertia"),
            share("velocity"),
            share("advance"),
            m.contacts,
            m.iterations
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn step(quick: bool, robot: &str, format: Format) -> Result<ExitCode, UsageError> {
    let description = sim::robot::description(robot).or_else(|e| usage(e.to_string()))?;
    let title = description.title.clone();
    let arm = sim::robot::bench_arm(description).or_else(|e| usage(e.to_string()))?;
    let rows = experiments::bench::run_step(quick, &arm);
    let per_leaf = experiments::bench::per_leaf(&rows);
    if format == Format::Json {
        print_json(&serde_json::json!({"rows": rows, "per_added_leaf_ns": per_leaf}));
    } else {
        let body: Vec<Vec<String>> = rows
            .iter()
            .map(|r| {
                vec![
                    r.case.clone(),
                    format!("{:.0}", r.median_ns),
                    r.target_ns.map_or("-".into(), |t| format!("≤ {t:.0}")),
                    r.target_ns.map_or("-".into(), |t| {
                        if r.median_ns <= t {
                            "yes".into()
                        } else {
                            "no".into()
                        }
                    }),
                ]
            })
            .collect();
        out!(
            "median ns per call on the {title} (joint limits, damping, posture and 20 collision spheres in every step)"
        );
        out!(
            "{}",
            render(&["case", "median ns", "target", "meets"], &body)
        );
        if let Some(ns) = per_leaf {
            out!(
                "cost per added relation leaf: {ns:.0} ns (least-squares slope over the control-step rows)"
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn forms(quick: bool, format: Format) -> Result<ExitCode, UsageError> {
    let rows = experiments::bench::run(quick);
    if format == Format::Json {
        print_json(&rows);
    } else {
        let body: Vec<Vec<String>> = rows
            .iter()
            .map(|r| {
                vec![
                    r.form.clone(),
                    format!("{:.1}", r.generated_ns),
                    format!("{:.0}", r.reference_ns),
                    format!("{:.0}", r.finite_difference_ns),
                    format!("{:.0}x", r.reference_ratio),
                    format!("{:.1}x", r.fd_ratio),
                    r.ops.to_string(),
                    if r.meets_targets { "yes" } else { "no" }.into(),
                ]
            })
            .collect();
        out!(
            "median ns per call of value + both Jacobians + curvature (targets: ≤ {} ns, ≥ {}x the reference)",
            experiments::bench::TARGET_NS,
            experiments::bench::TARGET_RATIO
        );
        out!(
            "{}",
            render(
                &[
                    "form",
                    "generated",
                    "reference",
                    "finite diff",
                    "ref/gen",
                    "fd/gen",
                    "ops",
                    "targets"
                ],
                &body
            )
        );
    }
    Ok(ExitCode::SUCCESS)
}
