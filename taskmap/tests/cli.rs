//! The `taskmap` binary: forms, E2 and bad input (one-line error, exit code 2, no panic).

use std::process::{Command, Output};

fn taskmap(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskmap"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const LINE_Z: &str = r#"{"line":{"point":[0,0,0],"direction":[0,0,1]}}"#;
const LINE_OFF: &str = r#"{"line":{"point":[0.01,0,0.3],"direction":[0,0,-2]}}"#;

#[test]
fn forms_list_shows_every_form_with_its_rank_and_registrations() {
    let o = taskmap(&["forms", "list", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let list: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    let listed: Vec<(String, u64)> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["name"].as_str().unwrap().to_string(),
                f["rank"].as_u64().unwrap(),
            )
        })
        .collect();
    let built: Vec<(String, u64)> = relations::registry::forms()
        .iter()
        .map(|f| (f.info().name.to_string(), f.info().rank as u64))
        .collect();
    assert_eq!(listed, built);
    let gap = list
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == "point_plane_gap")
        .unwrap();
    assert_eq!(gap["registrations"][2]["type"], "CLEAR_SUPPORT");
    assert_eq!(gap["registrations"][2]["params"][0]["default"], 0.05);
    assert_eq!(gap["behaviour"]["progress"], 0);
    let table = stdout(&taskmap(&["forms", "list"]));
    assert!(
        table.contains("line_coincidence") && table.contains("translate(axis(S)), rotate(axis(S))"),
        "{table}"
    );
}

#[test]
fn forms_show_prints_source_and_op_counts() {
    let o = taskmap(&["forms", "show", "plane_coincidence"]);
    assert!(o.status.success());
    let text = stdout(&o);
    assert!(
        text.contains("form plane_coincidence(S: Plane, R: Plane)") && text.contains("ops"),
        "{text}"
    );
}

#[test]
fn forms_eval_picks_the_branch_and_reports_rank() {
    let o = taskmap(&[
        "forms",
        "eval",
        "line_coincidence",
        "--subject",
        LINE_OFF,
        "--reference",
        LINE_Z,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    // The subject points down, so the branch with the smaller residual is z = −1.
    assert_eq!(v["branch"], -1.0);
    assert_eq!(v["rank"], 4);
    assert_eq!(v["jac_subject"].as_array().unwrap().len(), 6);
    assert_eq!(v["jac_subject"][0].as_array().unwrap().len(), 6);
    assert_eq!(v["complete"]["equality"], false);
    let x: Vec<f64> = v["x"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(x[..3].iter().all(|d| d.abs() < 1e-15));
    assert!(
        ((x[3] * x[3] + x[4] * x[4] + x[5] * x[5]).sqrt() - 0.01).abs() < 1e-12,
        "{x:?}"
    );
}

#[test]
fn forms_eval_applies_units_to_parameters() {
    let point = r#"{"point":[0,0,0.005]}"#;
    let plane = r#"{"plane":{"point":[0,0,0],"normal":[0,0,1]}}"#;
    let o = taskmap(&[
        "forms",
        "eval",
        "point_plane_gap",
        "--subject",
        point,
        "--reference",
        plane,
        "--param",
        "gap=5mm",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert!(v["x"][0].as_f64().unwrap().abs() < 1e-15);
    assert_eq!(v["complete"]["equality"], true);
    assert_eq!(v["complete"]["inequality"], true);
}

#[test]
fn bad_input_is_a_one_line_error_with_exit_code_2() {
    let cases: [&[&str]; 8] = [
        &[
            "forms",
            "eval",
            "line_coincidence",
            "--subject",
            "{not json",
            "--reference",
            LINE_Z,
        ],
        &[
            "forms",
            "eval",
            "line_coincidence",
            "--subject",
            r#"{"point":[0,0,0]}"#,
            "--reference",
            LINE_Z,
        ],
        &[
            "forms",
            "eval",
            "line_coincidence",
            "--subject",
            r#"{"line":{"point":[0,0,0],"direction":[0,0,0]}}"#,
            "--reference",
            LINE_Z,
        ],
        &[
            "forms",
            "eval",
            "no_such_form",
            "--subject",
            LINE_Z,
            "--reference",
            LINE_Z,
        ],
        &[
            "forms",
            "eval",
            "line_coincidence",
            "--subject",
            LINE_Z,
            "--reference",
            LINE_Z,
            "--branch",
            "2",
        ],
        &[
            "forms",
            "eval",
            "line_coincidence",
            "--subject",
            LINE_Z,
            "--reference",
            LINE_Z,
            "--param",
            "gap=1mm",
        ],
        &[
            "forms",
            "eval",
            "plane_coincidence",
            "--subject",
            r#"{"plane":{"point":[0,0,0],"normal":[0,0,1]}}"#,
            "--reference",
            r#"{"plane":{"point":[0,0,0],"normal":[0,0,1]}}"#,
            "--param",
            "gap=3deg",
        ],
        &["forms", "show", "nope"],
    ];
    for args in cases {
        let o = taskmap(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && !err.contains("panicked"),
            "{err}"
        );
    }
}

#[test]
fn e2_tables_pass_and_print_json() {
    for which in ["invariance", "composition"] {
        let o = taskmap(&["e2", which, "--format", "json"]);
        assert!(o.status.success(), "{which}: {}", stdout(&o));
        let rows: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
        assert!(rows.as_array().unwrap().iter().all(|r| r["pass"] == true));
    }
}

fn repo(path: &str) -> String {
    format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn validate_accepts_the_task_families_and_explains_refusals() {
    for scene in experiments::reuse::FAMILIES {
        let o = taskmap(&[
            "validate",
            &repo(&format!("examples/{scene}.topology.json")),
            "--scene",
            scene,
        ]);
        assert_eq!(o.status.code(), Some(0), "{scene}: {}", stdout(&o));
    }
    let dir = std::env::temp_dir().join(format!("taskmap-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    let text = std::fs::read_to_string(repo("examples/stacking.topology.json"))
        .unwrap()
        .replace("\"feature\": \"top\"", "\"feature\": \"tpo\"");
    std::fs::write(&bad, text).unwrap();
    let o = taskmap(&[
        "validate",
        bad.to_str().unwrap(),
        "--scene",
        "stacking",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["valid"], false);
    assert!(
        v["diagnostics"]
            .as_array()
            .unwrap()
            .iter()
            .any(|d| d["code"] == "unknown-feature" && d["hint"] == "did you mean `top`?")
    );
    // A traversal past the bound its form declares (one turn) is refused with the bound and
    // where the value is, not folded into a shorter one.
    let far = dir.join("far.json");
    let text = std::fs::read_to_string(repo("examples/circular_orbit.topology.json"))
        .unwrap()
        .replace("\"value\": 120", "\"value\": 400");
    std::fs::write(&far, text).unwrap();
    let o = taskmap(&[
        "validate",
        far.to_str().unwrap(),
        "--scene",
        "circular_orbit",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let out = stdout(&o);
    assert!(
        out.contains("/relations/2/constraints/target/value") && out.contains("|target| ≤ 360 deg"),
        "{out}"
    );
    // Unreadable input: missing file, non-UTF-8 bytes, not JSON, unknown scene.
    let garbage = dir.join("garbage.json");
    std::fs::write(&garbage, [0xff, 0xfe, 0x00, 0x81]).unwrap();
    let not_json = dir.join("not.json");
    std::fs::write(&not_json, "{\"entities\": [").unwrap();
    for args in [
        vec!["validate", "/nonexistent/x.json", "--scene", "stacking"],
        vec!["validate", garbage.to_str().unwrap(), "--scene", "stacking"],
        vec![
            "validate",
            not_json.to_str().unwrap(),
            "--scene",
            "stacking",
        ],
        vec!["validate", bad.to_str().unwrap(), "--scene", "kitchen"],
    ] {
        let o = taskmap(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_relation_the_robot_cannot_act_on_is_a_warning_for_validate_and_a_refusal_for_run() {
    // A valid one-relation topology whose operands the robot never holds (issue 13's nut key).
    let dir = std::env::temp_dir().join(format!("taskmap-cli-idle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = repo("tests/fixtures/nut_key_parallel.topology.json");
    let path = path.as_str();
    let o = taskmap(&["validate", path, "--scene", "nut_insertion"]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    assert!(
        stdout(&o).contains("warning[nothing-moves] at /phases/0/active/0: nothing moves `nut`"),
        "{}",
        stdout(&o)
    );
    let out = dir.join("run");
    let o = taskmap(&[
        "run",
        path,
        "--scene",
        "nut_insertion",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    assert!(
        stderr(&o).contains("refused before simulating") && stderr(&o).contains("`parallel`"),
        "{}",
        stderr(&o)
    );
    assert!(!out.join("report.json").exists(), "nothing was simulated");
    std::fs::remove_dir_all(&dir).ok();
}

fn has_number(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(_) => true,
        serde_json::Value::Array(a) => a.iter().any(has_number),
        serde_json::Value::Object(m) => m.values().any(has_number),
        _ => false,
    }
}

#[test]
fn world_description_has_features_and_vocabulary_but_no_coordinates() {
    let o = taskmap(&["world", "stacking", "--format", "json"]);
    assert!(o.status.success());
    let w: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(!has_number(&w), "W_sem must not contain numbers");
    let red = w["entities"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "red_block")
        .unwrap();
    let bottom = red["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == "bottom")
        .unwrap();
    assert_eq!(bottom["kind"], "Plane");
    assert_eq!(w["vocabulary"].as_array().unwrap().len(), 11);
    let text = stdout(&taskmap(&["world", "door_articulation"]));
    assert!(text.contains("states closed, open"), "{text}");
}

#[test]
fn schemas_describe_every_relation_type() {
    let o = taskmap(&["schema", "topology"]);
    let s: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let text = s.to_string();
    for t in [
        "REACH_AFFORDANCE",
        "ALIGN_AFFORDANCES",
        "GRIPPER_COMMAND",
        "Preserve the relative pose captured at activation",
    ] {
        assert!(text.contains(t), "{t}");
    }
    let o = taskmap(&["schema", "catalog"]);
    assert!(serde_json::from_str::<serde_json::Value>(&stdout(&o)).is_ok());
}

#[test]
fn table_reuse_prints_table_v_from_executions() {
    let o = taskmap(&["table", "reuse", "--seeds", "1", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 7, "the seven families of Table V");
    let row = |family: &str| rows.iter().find(|r| r["family"] == family).unwrap();
    for family in ["stacking", "transfer", "circular_orbit"] {
        assert_eq!(row(family)["successes"], 1, "{family}: {}", row(family));
    }
    assert_eq!(
        row("stacking")["relations"],
        serde_json::json!(["RA", "ALN", "EC", "CS", "MRP"])
    );
    assert_eq!(
        row("circular_orbit")["primitives"],
        serde_json::json!(["Circle", "Line", "Point"])
    );
    for family in ["nut_insertion", "cutting", "surface_wiping"] {
        assert_eq!(row(family)["successes"], 1, "{family}: {}", row(family));
    }
    // Every family has a scene model; the exit code says whether every seed succeeded.
    assert!(rows.iter().all(|r| r["skipped"].is_null()));
    let all = rows.iter().all(|r| r["successes"] == r["seeds"]);
    assert_eq!(o.status.code(), Some(if all { 0 } else { 1 }));
}

#[test]
fn ablate_lock_reproduces_the_lock_effect_with_opposing_forces() {
    let o = taskmap(&["ablate", "lock", "--seeds", "1", "--format", "json"]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v["reproduced"], true);
    let rows = v["rows"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "Align–insert",
            "Align–traverse",
            "Directional alignment–progress"
        ]
    );
    for r in rows {
        let [relation, lock] = r["conditions"].as_array().unwrap().as_slice() else {
            panic!("two conditions: {r}");
        };
        assert_eq!(relation["completed"], 1, "{r}");
        assert_eq!(lock["completed"], 0, "{r}");
        let error = |c: &serde_json::Value| c["progress_error"]["median"].as_f64().unwrap();
        assert!(error(relation) <= 1.0, "{r}");
        assert!(error(lock) - error(relation) >= 20.0, "{r}");
        assert!(relation["cosine"].is_null(), "no lock, no cosine: {r}");
        let cosine = lock["cosine"]["median"].as_f64().unwrap();
        assert!(cosine < -0.99, "the lock opposes progress: {r}");
    }
}

#[test]
fn e3_compares_release_after_entry_with_release_after_seating() {
    let o = taskmap(&["e3", "--format", "json"]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v["only_in_n1"], serde_json::json!(["seat_align", "seat"]));
    let [n0, n1] = v["executions"].as_array().unwrap().as_slice() else {
        panic!("N0 and N1: {v}");
    };
    assert_eq!(n0["release"][0], "entry");
    assert_eq!(n1["release"][0], "insert");
    let released = |e: &serde_json::Value| e["release"][1].as_f64().unwrap();
    assert!(released(n1) > released(n0), "N1 holds the nut longer: {v}");
    // N1 releases a seated nut; N0 lets go of it above the peg.
    assert!(n1["height_at_release"].as_f64().unwrap() <= 1.0, "{v}");
    assert!(n0["height_at_release"].as_f64().unwrap() > 10.0, "{v}");
    assert!(n1["final_height"].as_f64().unwrap().abs() <= 1.5, "{v}");
    // One verdict: N0's entry alignment no longer holds once the nut has tipped.
    assert_eq!(n1["success"], true, "{v}");
    assert_eq!(n0["success"], false, "{v}");
    assert!(
        n0["reasons"][0].as_str().unwrap().contains("`align_axis`"),
        "{v}"
    );
}

#[test]
fn e2_invariance_takes_its_configurations_from_executions() {
    let dir = std::env::temp_dir().join(format!("taskmap-e2-runs-{}", std::process::id()));
    let run_dir = dir.join("stacking");
    let o = taskmap(&[
        "run",
        &repo("examples/stacking.topology.json"),
        "--scene",
        "stacking",
        "--out",
        run_dir.to_str().unwrap(),
        // The run's report is the question, not its video: a small one renders quickly.
        "--video-size",
        "320x180",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = taskmap(&[
        "e2",
        "invariance",
        "--from-runs",
        dir.to_str().unwrap(),
        "--paper",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    let forms: Vec<&str> = rows
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["form"].as_str().unwrap())
        .collect();
    // Stacking uses two of the paper's eight forms: plane coincidence and the point–plane gap.
    assert_eq!(forms, ["plane_coincidence", "point_plane_gap"]);
    for r in rows.as_array().unwrap() {
        assert_eq!(r["pass"], true, "{r}");
        assert_eq!(r["configurations"], 8, "{r}");
    }
    let none = taskmap(&["e2", "invariance", "--from-runs", "/no/such/dir"]);
    assert_eq!(none.status.code(), Some(2));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_timestep_outside_its_bounds_is_refused_with_the_value_given() {
    let stacking = repo("examples/stacking.topology.json");
    let cases: [&[&str]; 6] = [
        &[
            "run",
            &stacking,
            "--scene",
            "stacking",
            "--timestep",
            "0.003",
        ],
        &["table", "reuse", "--timestep", "0"],
        &["bench", "sim", "--timestep", "1ms"],
        &[
            "stress",
            "stacking",
            "--fault",
            "push:5@3",
            "--timestep",
            "-0.001",
        ],
        &["ablate", "lock", "--timestep", "NaN"],
        &["e3", "--timestep", "0.01"],
    ];
    for args in cases {
        let o = taskmap(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        let given = args[args.len() - 1];
        assert!(
            err.contains(&format!("timestep `{given}`")) && err.contains("0.0001 to 0.002"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn robots_are_listed_shown_and_refused_by_name() {
    let list = taskmap(&["robots", "list"]);
    assert!(
        list.status.success() && stdout(&list).contains("panda"),
        "{}",
        stdout(&list)
    );
    let show = taskmap(&["robots", "show", "panda", "--format", "json"]);
    assert!(show.status.success(), "{}", stderr(&show));
    let summary: serde_json::Value = serde_json::from_str(&stdout(&show)).unwrap();
    assert_eq!(summary["joints"].as_array().map(Vec::len), Some(7));
    assert_eq!(
        summary["links"].as_array().and_then(|l| l.last()),
        Some(&"panda_hand".into())
    );
    // A robot nobody ships, on a command that simulates and on one that only reads a scene.
    for args in [
        vec![
            "run",
            "examples/stacking.topology.json",
            "--scene",
            "stacking",
            "--robot",
            "ur10",
        ],
        vec!["world", "stacking", "--robot", "ur10"],
    ] {
        let mut args = args.clone();
        let topology = repo("examples/stacking.topology.json");
        if args[0] == "run" {
            args[1] = &topology;
        }
        let o = taskmap(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("no robot `ur10`") && stderr(&o).contains("panda"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn robots_spheres_fits_reports_and_writes_only_the_collision_block() {
    let dir = std::env::temp_dir().join(format!("taskmap-cli-spheres-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("robot.json");
    let shipped = std::fs::read_to_string(repo("robots/panda/robot.json")).unwrap();
    std::fs::write(&file, &shipped).unwrap();
    let path = file.to_str().unwrap();
    let o = taskmap(&["robots", "spheres", path, "--count", "3", "--write"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("3 spheres fitted to panda_hand's box")
            && stdout(&o).contains("coverage"),
        "{}",
        stdout(&o)
    );
    let written = std::fs::read_to_string(&file).unwrap();
    let before = |t: &str| t[..t.find("\"collision\"").unwrap()].to_string();
    assert_eq!(
        before(&written),
        before(&shipped),
        "only the collision block changes"
    );
    let d = robots::Description::load(&file).expect("the written description reads");
    assert_eq!((d.collision.count, d.collision.spheres.len()), (3, 3));
    assert!(d.collision.coverage > 0.4 && d.collision.coverage < 1.0);
    for bad in [["--overhang", "0.5"], ["--count", "0"]] {
        let o = taskmap(&["robots", "spheres", "panda", bad[0], bad[1]]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_scene_names_the_robot_s_hand_hand() {
    let o = taskmap(&["world", "stacking", "--robot", "panda"]);
    let text = stdout(&o);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        text.contains("- hand (RobotLink; gripper)") && !text.contains("panda_hand"),
        "{text}"
    );
}

/// On a robot, what cannot run is refused before anything connects, with every reason at
/// once; the FCI's options need `--fci`, and an MCP server on a robot needs the operator's
/// `--yes`.
#[test]
fn a_run_on_a_robot_refuses_what_cannot_run_before_connecting() {
    let door = repo("examples/door_articulation.topology.json");
    let o = taskmap(&[
        "run",
        &door,
        "--scene",
        "door_articulation",
        "--robot",
        "fr3",
        "--fci",
        "192.0.2.1",
        "--fault",
        "push:10@1",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("refused before the robot moves"), "{e}");
    assert!(e.contains("--fault push:10@1"), "{e}");
    assert!(
        e.contains("is articulated, and nothing measures its joints"),
        "{e}"
    );
    let stacking = repo("examples/stacking.topology.json");
    for args in [
        vec![
            "run",
            &stacking,
            "--scene",
            "stacking",
            "--poses",
            "poses.jsonl",
        ],
        vec!["run", &stacking, "--scene", "stacking", "--dry-run"],
        vec!["mcp", "--fci", "192.0.2.1"],
    ] {
        let o = taskmap(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}
