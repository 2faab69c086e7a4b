//! `taskmap robots`: the robots a run can drive, and what each one is once compiled.

use std::process::ExitCode;

use clap::Subcommand;

use super::{Format, UsageError, print_json, usage};

/// `taskmap robots` subcommands.
#[derive(Subcommand, Debug)]
pub enum RobotsCommand {
    /// The shipped robots, one a line.
    List,
    /// One robot: its joints and their limits, its chain, its mass and where its tool centre
    /// is at home, read from its compiled model.
    Show {
        /// A shipped robot's name or a description file's path.
        name: String,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

pub(super) fn robots(command: RobotsCommand) -> Result<ExitCode, UsageError> {
    let registry = robots::Registry::shipped();
    match command {
        RobotsCommand::List => {
            for name in registry.names() {
                match registry.find(&name) {
                    Ok(d) => out!("{name:<10} {} joints  {}", d.joints.len(), d.title),
                    Err(e) => out!(
                        "{name:<10} unreadable: {}",
                        e.to_string().replace('\n', " ")
                    ),
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        RobotsCommand::Show { name, format } => {
            let description = sim::robot::description(&name).or_else(|e| usage(e.to_string()))?;
            let summary = sim::robot::summary(description).or_else(|e| usage(e.to_string()))?;
            if format == Format::Json {
                print_json(&summary);
                return Ok(ExitCode::SUCCESS);
            }
            out!("{} — {}", summary.name, summary.title);
            out!("chain: {}", summary.links.join(" → "));
            out!("mass: {:.2} kg", summary.mass);
            let [x, y, z] = summary.home_tcp;
            let [ax, ay, az] = summary.home_approach;
            out!(
                "tool centre at home: ({x:.3}, {y:.3}, {z:.3}) m, approaching along ({ax:.2}, {ay:.2}, {az:.2})"
            );
            out!(
                "{:<16} {:>9} {:>9} {:>9} {:>8}",
                "joint",
                "min rad",
                "max rad",
                "rad/s",
                "Nm"
            );
            for (joint, lo, hi, v, t) in &summary.joints {
                out!("{joint:<16} {lo:>9.4} {hi:>9.4} {v:>9.3} {t:>8.1}");
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
