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
    let cpus =
        &indexed["spec"]["template"]["spec"]["containers"][0]["resources"]["requests"]["cpu"];
    assert_eq!(
        after(args, "--jobs"),
        cpus.as_str().unwrap_or_default(),
        "a worker for each CPU the pod asks for"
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

/// The instructions of a Containerfile, each as its keyword and the rest, with continued
/// lines joined and comments left out.
fn instructions(text: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    let mut pending = String::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('#') || (line.is_empty() && pending.is_empty()) {
            continue;
        }
        match line.strip_suffix('\\') {
            Some(part) => pending.push_str(part),
            None => {
                pending.push_str(line);
                let (keyword, rest) = pending.split_once(' ').unwrap_or((&pending, ""));
                out.push((keyword.to_uppercase(), rest.trim().to_string()));
                pending.clear();
            }
        }
    }
    out
}

/// The image's binary is where both manifests run it, built from every crate of the workspace
/// with the toolchain the repository pins, after setup.sh, and the command it checks the
/// build with is a taskmap command line.
#[test]
fn the_containerfile_builds_the_binary_the_manifests_run() {
    let file = "deploy/kubernetes/Containerfile";
    let text = std::fs::read_to_string(repo(file)).unwrap();
    let steps = instructions(&text);
    let all = |keyword: &str| -> Vec<&str> {
        steps
            .iter()
            .filter(|(k, _)| k == keyword)
            .map(|(_, rest)| rest.as_str())
            .collect()
    };
    let position = |keyword: &str, has: &str| {
        steps
            .iter()
            .position(|(k, rest)| k == keyword && rest.contains(has))
            .unwrap_or_else(|| panic!("{keyword} … {has} in {file}"))
    };

    let toolchain = std::fs::read_to_string(repo("rust-toolchain.toml")).unwrap();
    let channel = toolchain
        .lines()
        .find_map(|l| l.strip_prefix("channel = "))
        .expect("a pinned channel")
        .trim_matches('"');
    let from = all("FROM");
    assert_eq!(from.len(), 1, "{from:?}");
    assert!(
        from[0].contains(&format!("/rust:{channel}-")),
        "the pinned toolchain {channel}: {from:?}"
    );

    let workdir = all("WORKDIR");
    assert_eq!(workdir, ["/taskmap"], "built in place at /taskmap");
    let binary = format!("{}/target/release/taskmap", workdir[0]);
    assert!(
        !text.contains("CARGO_TARGET_DIR") && !text.contains("--target-dir"),
        "the binary under the repository's target/"
    );
    let setup = position("RUN", "bash scripts/setup.sh");
    let build = position("RUN", "cargo build --release --locked -p taskmap");
    let copies: Vec<Vec<&str>> = all("COPY")
        .iter()
        .map(|c| c.split_whitespace().collect())
        .collect();
    let copied = |path: &str| {
        steps[..setup]
            .iter()
            .filter(|(k, _)| k == "COPY")
            .map(|(_, rest)| rest.split_whitespace().collect::<Vec<_>>())
            .any(|words| {
                let (to, from) = words.split_last().expect("COPY FROM… TO");
                from.contains(&path) && (*to == "./" || *to == path)
            })
    };
    for c in &copies {
        for from in &c[..c.len() - 1] {
            assert!(
                repo(from).exists(),
                "{file} copies {from}, which is not in the repository"
            );
        }
    }
    let cargo = std::fs::read_to_string(repo("Cargo.toml")).unwrap();
    let members = cargo
        .lines()
        .find_map(|l| l.strip_prefix("members = "))
        .expect("the workspace's members");
    let members: Vec<&str> = members
        .trim_matches(['[', ']'])
        .split(',')
        .map(|m| m.trim().trim_matches('"'))
        .collect();
    assert!(members.contains(&"taskmap"), "{members:?}");
    let needed = [
        "Cargo.toml",
        "Cargo.lock",
        "rust-toolchain.toml",
        ".cargo",
        "scripts",
        "examples",
    ];
    for path in members.iter().chain(&needed) {
        assert!(
            copied(path),
            "{file} copies {path} to /taskmap before setup.sh and the build"
        );
    }
    assert!(
        !copied("target") && !copied(".deps") && !copied("."),
        "no build output copied"
    );

    // The build is checked by running the binary from elsewhere, on a file of the image.
    let check = steps[build + 1..]
        .iter()
        .find(|(k, rest)| k == "RUN" && rest.contains(&binary))
        .map(|(_, rest)| rest.as_str())
        .unwrap_or_else(|| panic!("{file} runs {binary} once built"));
    let argv: Vec<String> = check
        .split_once(&binary)
        .map(|(_, args)| args)
        .unwrap_or_default()
        .split_whitespace()
        .map(str::to_string)
        .collect();
    let argv: Vec<String> = std::iter::once(binary.clone()).chain(argv).collect();
    let args = accepted(&argv);
    for a in args.iter().filter(|a| a.starts_with("/taskmap/")) {
        let inside = a.strip_prefix("/taskmap/").unwrap_or_default();
        assert!(repo(inside).exists(), "{a} is in the image");
    }

    // Both manifests run that binary, from the image the build comment tags.
    for manifest in [
        "deploy/kubernetes/sweep-job.yaml",
        "deploy/kubernetes/merge-job.yaml",
    ] {
        for doc in documents(manifest).iter().filter(|d| d["kind"] == "Job") {
            let container = &doc["spec"]["template"]["spec"]["containers"][0];
            assert_eq!(words(&container["command"])[0], binary, "{manifest}");
            let image = container["image"].as_str().unwrap();
            assert!(
                text.contains(&format!("-f {file} -t {image} .")),
                "{file} says how to build {image}, which {manifest} runs"
            );
        }
    }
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
