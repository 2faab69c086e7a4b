//! The benchmarks' own ratios: `bench step` reports what an added relation leaf costs, and
//! `bench sim` times a bare `mj_step` loop beside the run it replays, so the run's overhead
//! over the physics is measured, not assumed.

use std::process::{Command, Output};

fn taskmap(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskmap"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

#[test]
fn bench_step_reports_the_cost_per_added_leaf() {
    let v = json(&taskmap(&["bench", "step", "--quick", "--format", "json"]));
    let rows = v["rows"].as_array().unwrap();
    let leaves: Vec<u64> = rows.iter().map(|r| r["leaves"].as_u64().unwrap()).collect();
    assert_eq!(leaves, [1, 5, 10, 20, 0]);
    let per_leaf = v["per_added_leaf_ns"].as_f64().unwrap();
    let (one, twenty) = (
        rows[0]["median_ns"].as_f64().unwrap(),
        rows[3]["median_ns"].as_f64().unwrap(),
    );
    assert!(
        per_leaf > 0.0 && per_leaf < twenty,
        "{per_leaf} ns per leaf"
    );
    assert!(
        twenty > one,
        "twenty leaves cost more than one: {one} {twenty}"
    );
}

#[test]
fn bench_sim_times_bare_stepping_beside_the_run() {
    for (arg, dt) in [("0.001", 1e-3), ("0.002", 2e-3)] {
        let v = json(&taskmap(&[
            "bench",
            "sim",
            "--timestep",
            arg,
            "--format",
            "json",
        ]));
        for run in v.as_array().unwrap() {
            check_sim_run(run, dt);
        }
    }
}

fn check_sim_run(run: &serde_json::Value, dt: f64) {
    assert_eq!(run["success"], true, "{run}");
    assert_eq!(run["timestep_s"].as_f64(), Some(dt), "{run}");
    let steps = run["steps"].as_u64().unwrap();
    let simulated = run["simulated_s"].as_f64().unwrap();
    assert!((steps as f64 * dt - simulated).abs() < 2.0 * dt, "{run}");
    let (bare, stepping) = (
        run["bare_mj_step_s"].as_f64().unwrap(),
        run["stepping_s"].as_f64().unwrap(),
    );
    assert!(bare > 0.0 && stepping > 0.0, "{run}");
    let overhead = run["overhead_over_bare"].as_f64().unwrap();
    assert!((overhead - (stepping / bare - 1.0)).abs() < 1e-9, "{run}");
    // Every timed run's overhead, in order; the reported run is one of them and the median
    // lies within their range.
    let overheads: Vec<f64> = run["overheads_over_bare"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o.as_f64().unwrap())
        .collect();
    assert_eq!(overheads.len(), 5, "{run}");
    assert!(overheads.is_sorted(), "{run}");
    assert!(overheads.contains(&overhead), "{run}");
    let median = run["median_overhead_over_bare"].as_f64().unwrap();
    assert_eq!(median, overheads[2], "{run}");
    // mj_step inside the run took what the report says it took, against the same bare pass.
    let physics = run["physics_over_bare"].as_f64().unwrap();
    let share = run["share"]["physics"].as_f64().unwrap() * run["wall_s"].as_f64().unwrap();
    assert!((physics - (share / bare - 1.0)).abs() < 1e-9, "{run}");
    // MuJoCo timed every step of its own, profiled replay: parts are [name, seconds, calls].
    let step = run["mujoco"]["parts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p[0] == "step")
        .unwrap();
    assert_eq!(step[2].as_u64(), Some(steps), "{run}");
    assert!(step[1].as_f64().unwrap() > 0.0, "{run}");
}
