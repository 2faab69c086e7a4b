//! Sweeps in shards: `table reuse` and `stress` run as three processes (`--shard I/3 --lines
//! FILE`) and merged by `taskmap merge` print exactly the unsharded table, JSON and plot; the shard
//! comes from Slurm's or Kubernetes' variables when not given; bad shard arguments are one
//! line and exit code 2.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

const SCHEDULER: [&str; 4] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_CPUS_PER_TASK",
    "JOB_COMPLETION_INDEX",
];

/// The binary with `env` and none of the schedulers' variables the test itself may run under.
fn command(args: &[&str], env: &[(&str, &str)]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_taskmap"));
    c.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    for v in SCHEDULER {
        c.env_remove(v);
    }
    c.envs(env.iter().copied());
    c
}

fn taskmap(args: &[&str], env: &[(&str, &str)]) -> Output {
    command(args, env).output().expect("the binary runs")
}

fn spawn(args: &[&str]) -> Child {
    command(args, &[]).spawn().expect("the binary runs")
}

fn done(child: Child) -> Output {
    child.wait_with_output().expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskmap-shard-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The text without its last line (the timing, which a merge reports as summed run time),
/// and that line.
fn body_and_timing(text: &str) -> (String, String) {
    let (body, last) = text.trim_end().rsplit_once('\n').expect("several lines");
    (body.to_string(), last.to_string())
}

fn without(mut v: serde_json::Value, keys: [&str; 2]) -> serde_json::Value {
    for k in keys {
        v.as_object_mut().unwrap().remove(k).expect(k);
    }
    v
}

/// Two cheap families, two seeds: four items, dealt to three shards as 0 and 3, 1, and 2.
const SWEEP: [&str; 8] = [
    "table",
    "reuse",
    "--seeds",
    "2",
    "--families",
    "stacking,circular_orbit",
    "--jobs",
    "1",
];

fn sweep<'a>(more: &[&'a str]) -> Vec<&'a str> {
    SWEEP.iter().copied().chain(more.iter().copied()).collect()
}

/// Merging a shard's files with one left out or one given twice is refused with the items
/// named; a shard run again with its file runs nothing.
fn refusals_and_resume(files: &[&str]) {
    // A shard left out, or given twice, is named; nothing is printed but the one line.
    let o = taskmap(&["merge", files[0], files[2]], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o).trim_end(),
        "error: missing 1 of 4 items: stacking/seed1 (was a shard's file left out, or a shard not finished?)"
    );
    assert!(o.stdout.is_empty());
    let o = taskmap(&["merge", files[0], files[1], files[2], files[1]], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: 1 item(s) appear twice: stacking/seed1 ("),
        "{}",
        stderr(&o)
    );

    // A shard run again with its file runs nothing.
    let again = taskmap(&sweep(&["--shard", "2/3", "--lines", files[2]]), &[]);
    assert!(
        stdout(&again).contains("1 items, 0 run now, 1 already in"),
        "{}",
        stdout(&again)
    );
}

#[test]
fn table_reuse_in_three_shards_merges_into_exactly_the_unsharded_table() {
    let dir = temp("reuse");
    let (whole_png, merged_png) = (dir.join("whole.png"), dir.join("merged.png"));
    let whole_lines = dir.join("whole").join("all.jsonl");
    let shards: Vec<PathBuf> = (0..3)
        .map(|i| dir.join(format!("shard-{i}.jsonl")))
        .collect();
    let labels: Vec<String> = (0..3).map(|i| format!("{i}/3")).collect();
    // Every run at once, each its own process.
    let whole = spawn(&sweep(&[
        "--plot",
        path(&whole_png),
        "--lines",
        path(&whole_lines),
    ]));
    let whole_json = spawn(&sweep(&["--format", "json"]));
    let parts: Vec<Child> = (0..3)
        .map(|i| {
            spawn(&sweep(&[
                "--shard",
                &labels[i],
                "--lines",
                path(&shards[i]),
            ]))
        })
        .collect();
    let (whole, whole_json) = (done(whole), done(whole_json));
    for (i, part) in parts.into_iter().map(done).enumerate() {
        assert!(part.status.success(), "shard {i}: {}", stderr(&part));
        let said = stdout(&part);
        let items = [2, 1, 1][i];
        assert!(
            said.starts_with(&format!(
                "table reuse, shard {i}/3: {items} items, {items} run now"
            )),
            "{said}"
        );
    }
    assert!(
        matches!(whole.status.code(), Some(0 | 1)),
        "{}",
        stderr(&whole)
    );

    let files: Vec<&str> = shards.iter().map(|p| path(p)).collect();
    let merge = |more: &[&str]| {
        let args: Vec<&str> = ["merge"]
            .iter()
            .chain(&files)
            .chain(more)
            .copied()
            .collect();
        taskmap(&args, &[])
    };
    let merged = merge(&["--plot", path(&merged_png)]);
    assert_eq!(
        merged.status.code(),
        whole.status.code(),
        "{}",
        stderr(&merged)
    );
    let (body, timing) = body_and_timing(&stdout(&whole));
    let (merged_body, merged_timing) = body_and_timing(&stdout(&merged));
    assert_eq!(merged_body, body);
    assert!(timing.starts_with("4 runs on 1 workers in "), "{timing}");
    assert!(
        merged_timing.starts_with("4 runs from 3 shards in "),
        "{merged_timing}"
    );
    assert!(
        body.contains("stacking") && body.contains("circular_orbit"),
        "{body}"
    );
    assert_eq!(
        std::fs::read(&merged_png).unwrap(),
        std::fs::read(&whole_png).unwrap(),
        "the same plot"
    );

    let json = |o: &Output| -> serde_json::Value { serde_json::from_slice(&o.stdout).unwrap() };
    let merged_json = json(&merge(&["--format", "json"]));
    assert_eq!(merged_json["shards"], 3);
    assert_eq!(
        without(merged_json, ["run_seconds", "shards"]),
        without(json(&whole_json), ["wall_seconds", "workers"])
    );

    // The unsharded run's own lines merge into its table too, and a folder stands for its
    // files.
    let alone = taskmap(&["merge", path(whole_lines.parent().unwrap())], &[]);
    assert_eq!(body_and_timing(&stdout(&alone)).0, body);
    assert!(
        stdout(&alone).contains("4 runs from 1 shard in"),
        "{}",
        stdout(&alone)
    );

    refusals_and_resume(&files);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn stress_in_three_shards_merges_into_exactly_the_unsharded_table() {
    let dir = temp("stress");
    let stress = |more: &[&str]| -> Vec<String> {
        [
            "stress",
            "stacking",
            "--seeds",
            "2",
            "--fault",
            "drop@carry",
            "--fault",
            "push:0@5.5",
            "--magnitudes",
            "20,60",
            "--jobs",
            "1",
        ]
        .iter()
        .chain(more)
        .map(|s| s.to_string())
        .collect()
    };
    let run = |args: Vec<String>| spawn(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let (whole_png, merged_png) = (dir.join("whole.png"), dir.join("merged.png"));
    let whole = run(stress(&["--plot", path(&whole_png)]));
    let whole_json = run(stress(&["--format", "json"]));
    let shards: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("s{i}.jsonl"))).collect();
    let parts: Vec<Child> = (0..3)
        .map(|i| {
            run(stress(&[
                "--shard",
                &format!("{i}/3"),
                "--lines",
                path(&shards[i]),
            ]))
        })
        .collect();
    for (i, part) in parts.into_iter().map(done).enumerate() {
        assert!(part.status.success(), "shard {i}: {}", stderr(&part));
    }
    let (whole, whole_json) = (done(whole), done(whole_json));
    assert!(whole.status.success(), "{}", stderr(&whole));
    let files: Vec<&str> = shards.iter().map(|p| path(p)).collect();
    let merge = |more: &[&str]| {
        let args: Vec<&str> = ["merge"]
            .iter()
            .chain(&files)
            .chain(more)
            .copied()
            .collect();
        taskmap(&args, &[])
    };
    let merged = merge(&["--plot", path(&merged_png)]);
    assert!(merged.status.success(), "{}", stderr(&merged));
    let (body, _) = body_and_timing(&stdout(&whole));
    assert_eq!(body_and_timing(&stdout(&merged)).0, body);
    assert!(
        body.contains("push:20@5.5") && body.contains("push:60@5.5"),
        "{body}"
    );
    assert_eq!(
        std::fs::read(&merged_png).unwrap(),
        std::fs::read(&whole_png).unwrap(),
        "the same plot"
    );
    let json = |o: &Output| -> serde_json::Value { serde_json::from_slice(&o.stdout).unwrap() };
    assert_eq!(
        without(
            json(&merge(&["--format", "json"])),
            ["run_seconds", "shards"]
        ),
        without(json(&whole_json), ["wall_seconds", "workers"])
    );
    // The physics step is part of what the sweep is: a shard's file at 1 ms does not resume
    // at 2 ms.
    let at_2ms = taskmap(
        &stress(&["--shard", "0/3", "--lines", files[0], "--timestep", "0.002"])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
        &[],
    );
    let err = stderr(&at_2ms);
    assert_eq!(at_2ms.status.code(), Some(2), "{err}");
    assert!(
        err.contains("is a line of another sweep") && err.contains("\"timestep\":0.001"),
        "{err}"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn the_shard_comes_from_slurm_or_kubernetes_when_not_given() {
    let dir = temp("env");
    // One item, which shard 0 owns: the others run nothing and say which shard they are.
    let one = ["table", "reuse", "--seeds", "1", "--families", "transfer"];
    let lines = dir.join("lines.jsonl");
    let with = |more: &[&str], env: &[(&str, &str)]| {
        let args: Vec<&str> = one.iter().chain(more).copied().collect();
        taskmap(&args, env)
    };
    let json = |o: &Output| -> serde_json::Value {
        assert!(o.status.success(), "{}", stderr(o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ];
    let o = json(&with(
        &["--lines", path(&lines), "--format", "json"],
        &slurm,
    ));
    assert_eq!(o["shard"], "1/2");
    assert_eq!((o["items"].as_u64(), o["ran"].as_u64()), (Some(0), Some(0)));
    let k8s = [("JOB_COMPLETION_INDEX", "2")];
    let args = ["--shards", "3", "--lines", path(&lines), "--format", "json"];
    assert_eq!(json(&with(&args, &k8s))["shard"], "2/3");
    // --shard wins over the environment.
    let args = [
        "--shard",
        "3/4",
        "--lines",
        path(&lines),
        "--format",
        "json",
    ];
    assert_eq!(json(&with(&args, &slurm))["shard"], "3/4");
    // A shard needs a file for its lines.
    let o = with(&[], &slurm);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("SLURM_ARRAY_TASK_ID makes this shard 1/2, which needs --lines FILE"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(dir).ok();
}

/// More arguments, the environment, and what the error says.
type Case = (
    &'static [&'static str],
    &'static [(&'static str, &'static str)],
    &'static str,
);

#[test]
fn malformed_shard_arguments_are_one_line_and_exit_code_2() {
    let reuse = ["table", "reuse", "--seeds", "1", "--families", "transfer"];
    let cases: [Case; 13] = [
        (
            &["--shard", "3/3", "--lines", "x"],
            &[],
            "--shard `3/3`: the index must be below the count (0 to 2)",
        ),
        (
            &["--shard", "a/3", "--lines", "x"],
            &[],
            "--shard `a/3`: the index `a` is not a number",
        ),
        (
            &["--shard", "1/0", "--lines", "x"],
            &[],
            "the count must be at least 1",
        ),
        (&["--shard", "1:3", "--lines", "x"], &[], "expected I/N"),
        (&["--shard", "1/3"], &[], "--shard 1/3 needs --lines FILE"),
        (&["--shards", "4"], &[], "--shards 4 needs an index"),
        (
            &["--shards", "four"],
            &[("JOB_COMPLETION_INDEX", "1")],
            "--shards four: `four` is not a number",
        ),
        (
            &["--lines", "x"],
            &[("JOB_COMPLETION_INDEX", "1")],
            "JOB_COMPLETION_INDEX=1 needs --shards N",
        ),
        (
            &["--lines", "x", "--shards", "2"],
            &[("JOB_COMPLETION_INDEX", "-1")],
            "JOB_COMPLETION_INDEX=-1: `-1` is not a number",
        ),
        (
            &["--lines", "x"],
            &[("SLURM_ARRAY_TASK_ID", "2")],
            "SLURM_ARRAY_TASK_COUNT is not",
        ),
        (
            &["--lines", "x"],
            &[
                ("SLURM_ARRAY_TASK_ID", "4"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ],
            "number the array from 0 (#SBATCH --array=0-3)",
        ),
        (
            &["--shard", "0/2", "--lines", "x", "--plot", "p.png"],
            &[],
            "--plot draws the whole sweep",
        ),
        (
            &["--families", "stacking,nope"],
            &[],
            "--families: no family `nope` (families: stacking, nut_insertion",
        ),
    ];
    let check = |args: &[&str], env: &[(&str, &str)], why: &str| {
        let o = taskmap(args, env);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(why),
            "{args:?}: {err}"
        );
    };
    for (more, env, why) in cases {
        let args: Vec<&str> = reuse.iter().chain(more).copied().collect();
        check(&args, env, why);
    }
    check(
        &[
            "ablate", "lock", "--seeds", "1", "--shard", "2/2", "--lines", "x",
        ],
        &[],
        "--shard `2/2`: the index must be below the count",
    );
    check(
        &["merge", "/no/such/shard.jsonl"],
        &[],
        "cannot read /no/such/shard.jsonl",
    );
    check(&["merge", "/"], &[], "/ holds no .jsonl file");
}
