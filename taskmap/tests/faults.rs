//! Faults from the command line: malformed or inapplicable `--fault` specs are one line and
//! exit code 2, before anything is simulated; `taskmap stress` reports success per condition
//! with its Wilson interval and the regressions used.

use std::process::{Command, Output};

fn taskmap(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskmap"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn refused(args: &[&str], expected: &str) {
    let o = taskmap(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(expected), "{args:?}: {err}");
}

#[test]
fn malformed_faults_are_one_line_and_exit_2() {
    let run = |spec: &str| {
        [
            "run",
            "examples/stacking.topology.json",
            "--scene",
            "stacking",
            "--fault",
        ]
        .into_iter()
        .chain([spec])
        .map(str::to_string)
        .collect::<Vec<_>>()
    };
    for (spec, expected) in [
        ("push:ten@2", "NEWTONS `ten` is not a number"),
        (
            "push:10",
            "expected push:NEWTONS@SECONDS (the time after `@`)",
        ),
        ("nudge:red:0.05", "the time after `@`"),
        ("nudge:red:-1@2", "METRES must not be negative"),
        ("noise:2", "expected noise:MM,DEG"),
        ("mass:red:0", "FACTOR must be positive"),
        ("friction:x", "FACTOR `x` is not a number"),
        ("shake:3", "unknown fault `shake`"),
        ("drop", "expected one of drop@PHASE"),
        ("drop@", "PHASE is empty"),
        ("drop@fly", "PHASE `fly` is not a phase of the topology"),
        ("nudge:ghost:0.05@1", "ENTITY `ghost` is neither"),
        ("push:1e999@1", "NEWTONS `1e999` is not a number"),
    ] {
        let args = run(spec);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, expected);
    }
    refused(
        &[
            "stress",
            "stacking",
            "--fault",
            "mass:red:2",
            "--magnitudes",
            "1,0",
        ],
        "factor 0 must be positive",
    );
    refused(
        &[
            "stress",
            "stacking",
            "--fault",
            "push:1@1",
            "--magnitudes",
            "1,x",
        ],
        "--magnitudes: `x` is not a non-negative number",
    );
    refused(
        &["stress", "kitchen", "--fault", "push:1@1"],
        "no family `kitchen`",
    );
}

#[test]
fn stress_reports_success_with_its_interval_and_the_regressions() {
    let o = taskmap(&[
        "stress",
        "stacking",
        "--seeds",
        "2",
        "--fault",
        "drop@carry",
        "--fault",
        "friction:1",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let drop = &rows[0];
    assert_eq!(drop["family"], "stacking");
    assert_eq!(drop["fault"], "drop@carry");
    assert_eq!(drop["runs"], 2);
    assert_eq!(drop["successes"], 2, "{drop}");
    assert_eq!(
        drop["regressions"], 2,
        "one regression per dropped block: {drop}"
    );
    let [lo, hi] = [
        drop["wilson"][0].as_f64().unwrap(),
        drop["wilson"][1].as_f64().unwrap(),
    ];
    // Wilson's interval for 2 of 2 at 95 %: [0.342, 1].
    assert!((lo - 0.342).abs() < 1e-3 && hi == 1.0, "{lo} {hi}");
    assert_eq!(rows[1]["regressions"], 0, "undisturbed runs do not regress");
}
