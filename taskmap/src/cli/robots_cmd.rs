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
    /// Fits the hand's collision spheres to its collision geometry (the bodies the
    /// description's `collision.geometry` names) and reports the coverage they reach beside
    /// the description's own; `--write` records them in the description file.
    Spheres {
        /// A shipped robot's name or a description file's path.
        name: String,
        /// How many spheres (the description's `collision.count` if not given).
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..=64))]
        count: Option<u16>,
        /// How far a sphere may reach outside the geometry, in metres (the description's
        /// `collision.overhang` if not given).
        #[arg(long)]
        overhang: Option<f64>,
        /// Also fit this many spheres to each arm link (the description's
        /// `collision.links.count` if it has them).
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..=16))]
        link_count: Option<u16>,
        /// How far a link's sphere may reach outside its geometry, in metres (the
        /// description's `collision.links.overhang`, or 0.01).
        #[arg(long)]
        link_overhang: Option<f64>,
        /// Write the fitted spheres, their count, coverage and bulk into the description.
        #[arg(long)]
        write: bool,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

pub(super) fn robots(command: RobotsCommand) -> Result<ExitCode, UsageError> {
    let registry = robots::Registry::shipped();
    match command {
        RobotsCommand::Spheres {
            name,
            count,
            overhang,
            link_count,
            link_overhang,
            write,
            format,
        } => spheres(
            &registry,
            &name,
            [(count, overhang), (link_count, link_overhang)],
            write,
            format,
        ),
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

fn spheres(
    registry: &robots::Registry,
    name: &str,
    [(count, overhang), (link_count, link_overhang)]: [(Option<u16>, Option<f64>); 2],
    write: bool,
    format: Format,
) -> Result<ExitCode, UsageError> {
    let description = sim::robot::description(name).or_else(|e| usage(e.to_string()))?;
    let count = count.map_or(description.collision.count, usize::from);
    let overhang = overhang.unwrap_or(description.collision.overhang);
    let old_links = description.collision.links.as_ref();
    let links = link_count
        .map(usize::from)
        .or(old_links.map(|l| l.count))
        .map(|n| {
            let o = link_overhang.or(old_links.map(|l| l.overhang));
            (n, o.unwrap_or(DEFAULT_LINK_OVERHANG))
        });
    for (flag, o) in [
        ("--overhang", Some(overhang)),
        ("--link-overhang", link_overhang),
    ] {
        if let Some(o) = o
            && !(o.is_finite() && (0.0..=0.1).contains(&o))
        {
            return usage(format!("{flag} {o}: a distance from 0 to 0.1 m"));
        }
    }
    let fit = sim::sphere_fit::fit(description.clone(), count, overhang)
        .or_else(|e| usage(e.to_string()))?;
    let (was_coverage, was_bulk) =
        sim::sphere_fit::measure(&fit.solids, &description.collision.spheres);
    let link_fit = links
        .map(|(n, o)| sim::sphere_fit::fit_links(description.clone(), n, o).map(|f| (n, o, f)))
        .transpose()
        .or_else(|e| usage(e.to_string()))?;
    let collision = robots::Collision {
        geometry: description.collision.geometry.clone(),
        count,
        overhang,
        coverage: round(fit.coverage),
        bulk: round(fit.bulk),
        spheres: fit.spheres.clone(),
        links: link_fit.as_ref().map(|(n, o, f)| robots::LinkCollision {
            count: *n,
            overhang: *o,
            coverage: round(f.coverage),
            bulk: round(f.bulk),
            spheres: f.spheres.clone(),
        }),
    };
    if format == Format::Json {
        print_json(&collision);
    } else {
        let geoms: Vec<&str> = fit.solids.iter().map(|s| s.geom.as_str()).collect();
        out!(
            "{}: {} spheres fitted to {}",
            description.name,
            count,
            geoms.join(", ")
        );
        out!("{:>9} {:>9} {:>9} {:>9}", "x m", "y m", "z m", "radius m");
        for s in &fit.spheres {
            let [x, y, z] = s.center;
            out!("{x:>9.4} {y:>9.4} {z:>9.4} {:>9.4}", s.radius);
        }
        out!(
            "coverage {:.1} % of the geometry's volume, union {:.2}× its volume (the description's {} spheres: {:.1} %, {:.2}×)",
            100.0 * fit.coverage,
            fit.bulk,
            description.collision.spheres.len(),
            100.0 * was_coverage,
            was_bulk
        );
        if let Some((n, o, f)) = &link_fit {
            out!(
                "links: {n} spheres on each of {} links, reaching at most {:.0} mm out: coverage {:.1} % of their volume, union {:.2}× it",
                f.links.len(),
                o * 1e3,
                100.0 * f.coverage,
                f.bulk
            );
            for (link, geoms) in &f.links {
                out!("  {link:<28} {}", geoms.join(", "));
            }
        }
    }
    if write {
        let path = registry.path_of(name).or_else(|e| usage(e.to_string()))?;
        let text = std::fs::read_to_string(&path)
            .or_else(|e| usage(format!("{}: {e}", path.display())))?;
        let written = robots::with_collision(&text, &collision)
            .or_else(|e| usage(format!("{}: {e}", path.display())))?;
        std::fs::write(&path, written).or_else(|e| usage(format!("{}: {e}", path.display())))?;
        out!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// How far a link's sphere may reach outside its geometry when nothing says otherwise (m): a
/// link is kept clear of obstacles, not fitted into them, so some overhang costs little.
const DEFAULT_LINK_OVERHANG: f64 = 0.01;

/// Four significant decimals: the description keeps measured shares readable.
fn round(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}
