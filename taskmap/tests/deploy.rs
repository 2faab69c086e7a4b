//! The files in `deploy/`: the Kubernetes manifests parse as an Indexed Job and its merge on
//! one shared volume, the Slurm scripts submit a job array and a merge that waits for it (with
//! stand-ins for `sbatch`, `sinfo` and `taskmap`: taskmap/tests/slurm.rs runs them on a real
//! Slurm), and every taskmap command line they run is one the command line parser accepts.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Deserialize;
use serde_json::Value;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskmap-deploy-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every YAML document of a file, as JSON values.
fn documents(path: &str) -> Vec<Value> {
    let text = std::fs::read_to_string(repo(path)).unwrap();
    serde_norway::Deserializer::from_str(&text)
        .map(|doc| {
            let yaml = serde_norway::Value::deserialize(doc).expect("YAML");
            serde_json::to_value(yaml).expect("a JSON-like document")
        })
        .collect()
}

/// Checks that the parser takes `argv` (its first word is the program) and gives it back.
fn accepted(argv: &[String]) -> &[String] {
    let args = std::iter::once("taskmap".to_string()).chain(argv[1..].iter().cloned());
    if let Err(e) = taskmap::cli::accepts(args) {
        panic!("{argv:?} is not a taskmap command line: {e}");
    }
    &argv[1..]
}

fn after<'a>(args: &'a [String], flag: &str) -> &'a str {
    let at = args
        .iter()
        .position(|a| a == flag)
        .unwrap_or_else(|| panic!("{flag} in {args:?}"));
    &args[at + 1]
}

fn words(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("a list: {v}"))
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect()
}

/// A Job's container's command line, its volume mount and the claim behind it.
fn job(doc: &Value) -> (Vec<String>, String, String) {
    assert_eq!(
        (&doc["apiVersion"], &doc["kind"]),
        (&Value::from("batch/v1"), &Value::from("Job"))
    );
    let pod = &doc["spec"]["template"]["spec"];
    assert!(["Never", "OnFailure"].contains(&pod["restartPolicy"].as_str().unwrap()));
    let container = &pod["containers"][0];
    let mut argv = words(&container["command"]);
    argv.extend(words(&container["args"]));
    let mount = &container["volumeMounts"][0];
    let volume = pod["volumes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["name"] == mount["name"])
        .expect("the mounted volume");
    let claim = volume["persistentVolumeClaim"]["claimName"]
        .as_str()
        .unwrap();
    (
        argv,
        mount["mountPath"].as_str().unwrap().to_string(),
        claim.to_string(),
    )
}

#[test]
fn the_parser_check_fails_on_a_wrong_flag() {
    assert!(taskmap::cli::accepts(["taskmap", "table", "reuse", "--shards", "4"]).is_ok());
    assert!(taskmap::cli::accepts(["taskmap", "table", "reuse", "--shard-count", "4"]).is_err());
    assert!(
        taskmap::cli::accepts(["taskmap", "merge"]).is_err(),
        "merge needs files"
    );
}

#[test]
fn kubernetes_runs_an_indexed_job_of_shards_and_a_merge_on_one_volume() {
    let sweep = documents("deploy/kubernetes/sweep-job.yaml");
    let claim = sweep
        .iter()
        .find(|d| d["kind"] == "PersistentVolumeClaim")
        .expect("a claim");
    assert!(words(&claim["spec"]["accessModes"]).contains(&"ReadWriteMany".to_string()));
    let indexed = sweep.iter().find(|d| d["kind"] == "Job").expect("a Job");
    let spec = &indexed["spec"];
    assert_eq!(spec["completionMode"], "Indexed");
    let completions = spec["completions"].as_u64().unwrap();
    assert!((1..=completions).contains(&spec["parallelism"].as_u64().unwrap()));
    let (argv, mount, claim_name) = job(indexed);
    assert_eq!(claim["metadata"]["name"], claim_name.as_str());
    let args = accepted(&argv);
    assert_eq!(
        after(args, "--shards"),
        completions.to_string(),
        "--shards is the completions"
    );
    let lines = after(args, "--lines");
    assert!(
        lines.starts_with(&format!("{mount}/")),
        "{lines} on the shared volume"
    );
    assert!(
        lines.contains("$(JOB_COMPLETION_INDEX)"),
        "one file per index: {lines}"
    );

    let merge = documents("deploy/kubernetes/merge-job.yaml");
    let (argv, merge_mount, merge_claim) = job(&merge[0]);
    assert_eq!(
        merge_claim, claim_name,
        "the merge reads the shards' volume"
    );
    let args = accepted(&argv);
    assert_eq!(args[0], "merge");
    assert!(args[1].starts_with(&merge_mount), "{args:?}");
    assert_eq!(
        Path::new(&args[1]),
        Path::new(lines).parent().unwrap(),
        "the merge reads the folder the shards write"
    );
}

/// A stand-in for a program that records each call's arguments in `STUBS/NAME.N` and prints
/// `says` (for sbatch, what `sbatch --parsable` prints: a job id).
fn stub(dir: &Path, name: &str, says: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(
        &path,
        format!(
            "#!/bin/bash\nn=$(find \"$STUBS\" -name \"$(basename \"$0\").*\" | wc -l)\nprintf '%s\\0' \"$@\" > \"$STUBS/$(basename \"$0\").$n\"\nprintf '{says}'\n"
        ),
    )
    .unwrap();
    Command::new("chmod").arg("+x").arg(&path).status().unwrap();
    path
}

fn calls(dir: &Path, name: &str) -> Vec<Vec<String>> {
    (0..)
        .map(|n| dir.join(format!("{name}.{n}")))
        .take_while(|p| p.exists())
        .map(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            text.split_terminator('\0').map(str::to_string).collect()
        })
        .collect()
}

fn bash(script: &str, env: &[(&str, &str)]) {
    let o = Command::new("bash")
        .arg(repo(script))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .envs(env.iter().copied())
        .output()
        .expect("bash runs");
    assert!(
        o.status.success(),
        "{script}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn slurm_submits_an_array_of_shards_and_a_merge_after_it() {
    for script in [
        "deploy/slurm/submit.sh",
        "deploy/slurm/sweep.sbatch",
        "deploy/slurm/merge.sbatch",
        "deploy/kubernetes/run.sh",
    ] {
        let o = Command::new("bash")
            .arg("-n")
            .arg(repo(script))
            .output()
            .expect("bash runs");
        assert!(
            o.status.success(),
            "{script}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let sweep = std::fs::read_to_string(repo("deploy/slurm/sweep.sbatch")).unwrap();
    let array = sweep
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --array="))
        .expect("an array");
    assert!(
        array.starts_with("0-"),
        "taskmap numbers shards from 0: {array}"
    );

    let stubs = temp("slurm");
    let out = stubs.join("out");
    let (stubs_s, out_s) = (stubs.to_str().unwrap(), out.to_str().unwrap());
    stub(&stubs, "sbatch", "4242;cluster\\n");
    // Two partitions, the smaller of whose nodes have 2 CPUs (`+`: some have more).
    stub(&stubs, "sinfo", "8\\n2+\\n");
    let taskmap = stub(&stubs, "taskmap", "");
    let path = format!("{stubs_s}:{}", std::env::var("PATH").unwrap_or_default());
    let env = [
        ("STUBS", stubs_s),
        ("TASKMAP_SWEEP_OUT", out_s),
        ("SHARDS", "3"),
    ];
    let submit = |more: &[(&str, &str)]| {
        let all: Vec<(&str, &str)> = [("PATH", path.as_str())]
            .iter()
            .chain(&env)
            .chain(more)
            .copied()
            .collect();
        bash("deploy/slurm/submit.sh", &all);
    };
    submit(&[]);
    // What a task asks for never exceeds the smallest node (4 on a 2-CPU node pends forever).
    submit(&[("CPUS_PER_TASK", "3")]);
    let submitted = calls(&stubs, "sbatch");
    assert_eq!(submitted.len(), 4, "{submitted:?}");
    for (array, cpus) in [(&submitted[0], "2"), (&submitted[2], "3")] {
        assert!(array.contains(&"--array=0-2".to_string()), "{array:?}");
        assert!(
            array.contains(&format!("--cpus-per-task={cpus}")),
            "{array:?}"
        );
        assert_eq!(array.last().unwrap(), "deploy/slurm/sweep.sbatch");
    }
    assert_eq!(
        calls(&stubs, "sinfo").len(),
        1,
        "asked only without CPUS_PER_TASK"
    );
    // afterany: the merge runs however the tasks ended and names what is missing.
    assert!(
        submitted[1].contains(&"--dependency=afterany:4242".to_string()),
        "{submitted:?}"
    );
    assert_eq!(submitted[1].last().unwrap(), "deploy/slurm/merge.sbatch");

    // Each script run as Slurm runs it, with the stub in place of taskmap: the default
    // sweep, another one from TASKMAP_SWEEP, and the merge.
    let task = [
        ("TASKMAP", taskmap.to_str().unwrap()),
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
        ("SLURM_CPUS_PER_TASK", "4"),
    ];
    let run = |script: &str, more: &[(&str, &str)]| {
        let all: Vec<(&str, &str)> = env[..2].iter().chain(&task).chain(more).copied().collect();
        bash(script, &all);
    };
    run("deploy/slurm/sweep.sbatch", &[]);
    run(
        "deploy/slurm/sweep.sbatch",
        &[("TASKMAP_SWEEP", "ablate lock --seeds 2")],
    );
    run("deploy/slurm/merge.sbatch", &[]);
    let ran = calls(&stubs, "taskmap");
    assert_eq!(ran.len(), 3, "{ran:?}");
    let argv = |i: usize| -> Vec<String> {
        ["taskmap".to_string()]
            .into_iter()
            .chain(ran[i].clone())
            .collect()
    };
    for (i, sweep) in [(0, "table reuse --seeds 5"), (1, "ablate lock --seeds 2")] {
        let shard = argv(i);
        let args = accepted(&shard);
        assert_eq!(args[..sweep.split(' ').count()].join(" "), sweep);
        assert_eq!(after(args, "--jobs"), "4", "the task's CPUs: {args:?}");
        assert_eq!(after(args, "--lines"), format!("{out_s}/shard-2.jsonl"));
        assert!(
            !args.iter().any(|a| a.starts_with("--shard")),
            "Slurm's variables say the shard"
        );
    }
    let merge = argv(2);
    let args = accepted(&merge);
    assert_eq!(args[..2], ["merge", out_s]);
    std::fs::remove_dir_all(stubs).ok();
}
