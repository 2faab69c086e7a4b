//! `deploy/slurm/` on a real Slurm: the test starts a one-node cluster of its own (munged on its
//! own socket and key, slurmctld, slurmd; state, spool, logs and pid files in a temporary folder;
//! 127.0.0.1 on free ports), submits the sweep with `deploy/slurm/submit.sh` as the book tells a
//! user to (`docs/sweeps.md`), and checks the merged table against the unsharded `table reuse` run
//! by the same binary, through the faults a cluster has: the node set down and resumed while the
//! tasks run, a task requeued between its items, and, in a second sweep, a task killed for good,
//! whose items the merge must name. Every process it started is stopped by process id, also when
//! the test fails, and the test checks that none is left.
//!
//! Skipped, saying so, where Slurm is not installed (scripts/setup.sh installs it).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary cargo built for this test, debug or release: the jobs run it (through
/// `TASKMAP`) and so does the unsharded reference. A release build inside the tests would add
/// minutes for nothing the comparison needs.
const TASKMAP: &str = env!("CARGO_BIN_EXE_taskmap");

/// The sweep: four items, two a shard, 2-4 s each in the test build. The test requeues a
/// shard while its second item runs, so an item must last long enough to be caught running:
/// at the 1 ms step, optimised, one lasted 0.3 s and was done before the requeue came; a
/// 0.1 ms step is ten times the steps of the same run.
const SWEEP: &str = "table reuse --seeds 2 --families stacking,circular_orbit --timestep 0.0001";

/// What the test runs: munge's and Slurm's daemons and clients.
const PROGRAMS: [&str; 9] = [
    "munged",
    "mungekey",
    "slurmctld",
    "slurmd",
    "sbatch",
    "scontrol",
    "sinfo",
    "squeue",
    "scancel",
];

const PARTITION: &str = "taskmap";

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

/// A program on PATH or in the sbin folders Debian puts the daemons in (not on every PATH).
fn find(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/sbin", "/usr/local/sbin"].map(PathBuf::from))
        .map(|d| d.join(program))
        .find(|p| p.is_file())
}

/// Every program of [`PROGRAMS`], or the names of those missing.
fn installed() -> Result<Vec<PathBuf>, Vec<&'static str>> {
    let found: Vec<Option<PathBuf>> = PROGRAMS.iter().map(|p| find(p)).collect();
    let missing: Vec<&str> = PROGRAMS
        .iter()
        .zip(&found)
        .filter(|(_, f)| f.is_none())
        .map(|(p, _)| *p)
        .collect();
    if missing.is_empty() {
        Ok(found.into_iter().flatten().collect())
    } else {
        Err(missing)
    }
}

/// A command without the scheduler variables this test may itself run under, so that neither
/// Slurm's clients nor taskmap take the test for a job.
fn clean(program: impl AsRef<std::ffi::OsStr>) -> Command {
    let mut c = Command::new(program);
    for (k, _) in std::env::vars_os() {
        let k = k.to_string_lossy();
        if k.starts_with("SLURM_") || k.starts_with("SBATCH_") || k == "JOB_COMPLETION_INDEX" {
            c.env_remove(&*k);
        }
    }
    c
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

/// The lines a file holds whole (a line is written and flushed as its item ends).
fn complete_lines(path: &Path) -> usize {
    read(path).matches('\n').count()
}

/// The text without its last line (the timing, which a merge reports as summed run time),
/// and that line.
fn body_and_timing(text: &str) -> (String, String) {
    let (body, last) = text.trim_end().rsplit_once('\n').expect("several lines");
    (body.to_string(), last.to_string())
}

/// A signal to a process by id (bash's builtin: `kill` is not a program on every machine).
fn signal(pid: u32, signal: &str) {
    let _ = Command::new("bash")
        .args([
            "-c",
            "kill -s \"$0\" \"$1\" 2>/dev/null",
            signal,
            &pid.to_string(),
        ])
        .status();
}

/// Whether process `pid` runs and its command line or environment mention `needle` (a pid
/// that was reused by another process does not).
fn mentions(pid: u32, needle: &str) -> bool {
    ["cmdline", "environ"]
        .iter()
        .any(|f| std::fs::read(format!("/proc/{pid}/{f}")).is_ok_and(|b| text(&b).contains(needle)))
}

/// The processes whose command line or environment mention `needle`, but this one: the
/// daemons (their arguments name the folder), the job steps and scripts (they inherit
/// SLURM_CONF from slurmd) and the runs of taskmap (their --lines).
fn processes_mentioning(needle: &str) -> Vec<(u32, String)> {
    let me = std::process::id();
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|&pid| pid != me && mentions(pid, needle))
        .map(|pid| {
            let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
            (pid, text(&cmd).replace('\0', " ").trim().to_string())
        })
        .collect()
}

/// One job's or array task's state as `scontrol show job` has it.
#[derive(Debug)]
struct Job {
    state: String,
    reason: String,
    restarts: u32,
    exit: String,
    cpus_per_task: String,
}

impl Job {
    fn ended(&self) -> bool {
        [
            "COMPLETED",
            "FAILED",
            "CANCELLED",
            "TIMEOUT",
            "NODE_FAIL",
            "OUT_OF_MEMORY",
            "BOOT_FAIL",
            "DEADLINE",
            "PREEMPTED",
        ]
        .contains(&self.state.as_str())
    }
}

fn field(line: &str, key: &str) -> String {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(key)?.strip_prefix('='))
        .unwrap_or_default()
        .to_string()
}

/// A one-node Slurm cluster in a folder of its own; dropping it stops it.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    node: String,
    cpus: u32,
    programs: Vec<PathBuf>,
    /// The daemons started, by name and process id, in the order they started.
    daemons: Vec<(&'static str, u32)>,
    stopped: bool,
}

impl Cluster {
    fn program(&self, name: &str) -> &Path {
        let at = PROGRAMS
            .iter()
            .position(|p| *p == name)
            .unwrap_or_else(|| panic!("{name} is one of PROGRAMS"));
        &self.programs[at]
    }

    /// A Slurm command pointed at this cluster.
    fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = clean(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn run(&self, program: &str, args: &[&str]) -> Output {
        self.command(self.program(program))
            .args(args)
            .output()
            .unwrap_or_else(|e| panic!("{program} runs: {e}"))
    }

    /// Runs a client that must succeed; its standard output.
    fn ok(&self, program: &str, args: &[&str]) -> String {
        let o = self.run(program, args);
        assert!(
            o.status.success(),
            "{program} {args:?}: {}{}",
            text(&o.stderr),
            self.summary()
        );
        text(&o.stdout)
    }

    fn job(&self, id: &str) -> Option<Job> {
        let o = self.run("scontrol", &["show", "job", "--oneliner", id]);
        let line = text(&o.stdout);
        let line = line.lines().next().filter(|_| o.status.success())?;
        Some(Job {
            state: field(line, "JobState"),
            reason: field(line, "Reason"),
            restarts: field(line, "Restarts").parse().unwrap_or(0),
            exit: field(line, "ExitCode"),
            cpus_per_task: field(line, "CPUs/Task"),
        })
    }

    /// The job, which must be known.
    fn known(&self, id: &str) -> Job {
        self.job(id)
            .unwrap_or_else(|| panic!("Slurm knows job {id}{}", self.summary()))
    }

    fn node_state(&self) -> String {
        let o = self.run(
            "sinfo",
            &["--noheader", "--nodes", &self.node, "--format=%T"],
        );
        text(&o.stdout).trim().to_string()
    }

    /// Whether slurmctld runs: a client without one retries for minutes.
    fn controller_up(&self) -> bool {
        let folder = self.dir.display().to_string();
        (self.daemons.iter()).any(|&(name, pid)| name == "slurmctld" && mentions(pid, &folder))
    }

    /// The queue, the node and the daemons' logs' last lines, for a failure's message.
    fn summary(&self) -> String {
        let state = if self.controller_up() {
            let queue = self.run("squeue", &["--all", "--array", "--format=%i %T %r"]);
            format!("{}-- node: {}", text(&queue.stdout), self.node_state())
        } else {
            "slurmctld is not running".to_string()
        };
        let tail = |name: &str| {
            let log = read(&self.dir.join("log").join(name));
            let lines: Vec<&str> = log.lines().collect();
            lines[lines.len().saturating_sub(15)..].join("\n")
        };
        format!(
            "\n-- queue:\n{state}\n-- slurmctld.log:\n{}\n-- slurmd.log:\n{}\n-- folder: {}",
            tail("slurmctld.log"),
            tail("slurmd.log"),
            self.dir.display()
        )
    }

    /// Waits up to `limit` for `f` to give a value; panics with the cluster's state if not.
    fn until<T>(&self, what: &str, limit: Duration, mut f: impl FnMut() -> Option<T>) -> T {
        let start = Instant::now();
        loop {
            if let Some(v) = f() {
                return v;
            }
            assert!(
                start.elapsed() < limit,
                "{what}: not within {limit:?}{}",
                self.summary()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Starts munged, slurmctld and slurmd with everything under `dir`, and waits for the
    /// node to be idle.
    fn start(dir: &Path, programs: Vec<PathBuf>) -> Cluster {
        for sub in ["munge", "state", "spool", "log"] {
            std::fs::create_dir_all(dir.join(sub)).expect("the cluster's folders");
        }
        let mut cluster = Cluster {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
            node: String::new(),
            cpus: 0,
            programs,
            daemons: Vec::new(),
            stopped: false,
        };
        let munge = dir.join("munge");
        // munged refuses a socket folder others may write to.
        let o = Command::new("chmod")
            .arg("755")
            .arg(&munge)
            .output()
            .expect("chmod runs");
        assert!(o.status.success(), "chmod: {}", text(&o.stderr));
        let key = munge.join("munge.key");
        let socket = munge.join("socket");
        let o = clean(cluster.program("mungekey"))
            .arg("--create")
            .arg("--keyfile")
            .arg(&key)
            .output()
            .expect("mungekey runs");
        assert!(o.status.success(), "mungekey: {}", text(&o.stderr));
        let o = clean(cluster.program("munged"))
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--key-file={}", key.display()))
            .arg(format!("--pid-file={}", munge.join("pid").display()))
            .arg(format!("--log-file={}", munge.join("log").display()))
            .arg(format!("--seed-file={}", munge.join("seed").display()))
            .output()
            .expect("munged runs");
        assert!(o.status.success(), "munged: {}", text(&o.stderr));
        cluster.started("munged", &munge.join("pid"));

        // The node as slurmd finds this machine (its name is the host's short name, which
        // slurmctld also checks itself against), at most what the hardware has.
        let o = clean(cluster.program("slurmd"))
            .arg("-C")
            .output()
            .expect("slurmd -C runs");
        let hardware = text(&o.stdout);
        let node_line = hardware
            .lines()
            .find(|l| l.starts_with("NodeName="))
            .unwrap_or_else(|| panic!("slurmd -C describes the node: {hardware}"))
            .to_string();
        cluster.node = field(&node_line, "NodeName");
        cluster.cpus = field(&node_line, "CPUs")
            .parse()
            .unwrap_or_else(|_| panic!("CPUs in {node_line}"));
        let [controller, node_port] = free_ports();
        let user = text(
            &Command::new("id")
                .arg("-un")
                .output()
                .expect("id runs")
                .stdout,
        );
        let d = dir.display();
        let conf = format!(
            "\
ClusterName=taskmap-test
SlurmctldHost={node}(127.0.0.1)
SlurmctldPort={controller}
SlurmdPort={node_port}
SlurmUser={user}
SlurmdUser={user}
AuthType=auth/munge
CredType=cred/munge
# cred_expire is also how long a requeued job waits before it starts again.
AuthInfo=socket={socket},cred_expire=5
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/log/slurmctld.log
SlurmdLogFile={d}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
# Memory is not a resource here: with it, every job would take the whole node's.
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
MailProg=/bin/true
MpiDefault=none
# A node an administrator set down stays down until resumed, as on most clusters.
ReturnToService=1
SchedulerParameters=batch_sched_delay=0,sched_min_interval=100000,sched_interval=2,bf_interval=2
{node_line} NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName={PARTITION} Nodes={node} Default=YES MaxTime=INFINITE State=UP
",
            node = cluster.node,
            user = user.trim(),
            socket = socket.display(),
        );
        std::fs::write(&cluster.conf, conf).expect("slurm.conf written");

        let c = cluster.conf.display().to_string();
        let o = cluster
            .command(cluster.program("slurmctld"))
            .args(["-i", "-f", &c])
            .output()
            .expect("slurmctld runs");
        assert!(o.status.success(), "slurmctld: {}", text(&o.stderr));
        cluster.started("slurmctld", &dir.join("slurmctld.pid"));
        let o = cluster
            .command(cluster.program("slurmd"))
            .args(["-N", &cluster.node, "-f", &c])
            .output()
            .expect("slurmd runs");
        assert!(o.status.success(), "slurmd: {}", text(&o.stderr));
        cluster.started("slurmd", &dir.join("slurmd.pid"));
        cluster.until("the node idle", Duration::from_secs(30), || {
            (cluster.node_state() == "idle").then_some(())
        });
        cluster
    }

    /// Records a daemon that has forked, once its pid file names it.
    fn started(&mut self, name: &'static str, pid_file: &Path) {
        let limit = Duration::from_secs(20);
        let start = Instant::now();
        let pid = loop {
            if let Ok(pid) = read(pid_file).trim().parse::<u32>() {
                break pid;
            }
            assert!(
                start.elapsed() < limit,
                "{name} wrote no pid file {} within {limit:?}{}",
                pid_file.display(),
                self.summary()
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        self.daemons.push((name, pid));
    }

    /// Submits the sweep as docs/sweeps.md says, `SHARDS=2 … bash deploy/slurm/submit.sh`, into
    /// `out`; the array's and the merge's job ids.
    fn submit(&self, out: &Path, cpus_per_task: Option<&str>) -> (String, String) {
        let mut c = self.command("bash");
        c.arg(repo("deploy/slurm/submit.sh"))
            .env("SHARDS", "2")
            .env("TASKMAP", TASKMAP)
            .env("TASKMAP_SWEEP", SWEEP)
            .env("TASKMAP_SWEEP_OUT", out)
            .env_remove("CPUS_PER_TASK");
        if let Some(cpus) = cpus_per_task {
            c.env("CPUS_PER_TASK", cpus);
        }
        let o = c.output().expect("bash runs");
        let said = text(&o.stdout);
        assert!(
            o.status.success(),
            "submit.sh: {said}{}{}",
            text(&o.stderr),
            self.summary()
        );
        let id = |after: &str| {
            said.split_once(after)
                .and_then(|(_, rest)| rest.split_whitespace().next())
                .filter(|id| id.chars().all(|c| c.is_ascii_digit()))
                .unwrap_or_else(|| panic!("submit.sh names the {after}job: {said}"))
                .to_string()
        };
        (id("sweep "), id("merge "))
    }

    /// Cancels every job, stops the daemons by process id (TERM, then KILL after 10 s), then
    /// kills by id whatever else mentioning the folder is left (job steps outlive slurmd by
    /// design). The processes still there afterwards.
    fn stop(&mut self) -> Vec<(u32, String)> {
        if self.stopped {
            return Vec::new();
        }
        self.stopped = true;
        if self.controller_up() {
            let _ = self.run("scancel", &["--partition", PARTITION]);
            let start = Instant::now();
            while start.elapsed() < Duration::from_secs(10) {
                let q = self.run("squeue", &["--noheader", "--partition", PARTITION]);
                if !q.status.success() || q.stdout.is_empty() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
        }
        let folder = self.dir.display().to_string();
        let ours = |pid: u32| mentions(pid, &folder);
        for &(_, pid) in self.daemons.iter().rev() {
            if ours(pid) {
                signal(pid, "TERM");
            }
        }
        let start = Instant::now();
        while self.daemons.iter().any(|&(_, p)| ours(p))
            && start.elapsed() < Duration::from_secs(10)
        {
            std::thread::sleep(Duration::from_millis(50));
        }
        for &(_, pid) in &self.daemons {
            if ours(pid) {
                signal(pid, "KILL");
            }
        }
        for (pid, _) in processes_mentioning(&folder) {
            signal(pid, "KILL");
        }
        std::thread::sleep(Duration::from_millis(200));
        processes_mentioning(&folder)
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let panicking = std::thread::panicking();
        if panicking && !self.stopped {
            eprintln!("the cluster as the test failed:{}", self.summary());
        }
        let left = self.stop();
        if !left.is_empty() {
            eprintln!("still running after the cluster stopped: {left:?}");
        }
        if !panicking {
            std::fs::remove_dir_all(&self.dir).ok();
        }
    }
}

/// Two ports free on 127.0.0.1 a moment ago, for slurmctld and slurmd (a Slurm the machine
/// already runs keeps its 6817 and 6818).
fn free_ports() -> [u16; 2] {
    let a = std::net::TcpListener::bind("127.0.0.1:0").expect("a free port");
    let b = std::net::TcpListener::bind("127.0.0.1:0").expect("a free port");
    let port = |l: &std::net::TcpListener| l.local_addr().expect("its address").port();
    [port(&a), port(&b)]
}

fn temp() -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskmap-slurm-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).expect("a temporary folder");
    d
}

/// The unsharded sweep, by the same binary.
fn reference(plot: &Path) -> Child {
    clean(TASKMAP)
        .args(SWEEP.split(' '))
        .args(["--jobs", "1", "--plot"])
        .arg(plot)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs")
}

/// The process of taskmap writing `lines`, once it runs.
fn taskmap_writing(lines: &Path) -> Option<u32> {
    let lines = lines.display().to_string();
    processes_mentioning(&lines)
        .into_iter()
        .find(|(_, cmd)| cmd.starts_with(TASKMAP) && cmd.contains(&lines))
        .map(|(pid, _)| pid)
}

#[test]
fn a_sweep_on_a_real_slurm_survives_a_node_failure_and_a_requeue_and_a_lost_task_is_named() {
    let programs = match installed() {
        Ok(p) => p,
        Err(missing) => {
            eprintln!(
                "skipped: the real-Slurm test needs {} (bash scripts/setup.sh installs slurmctld, slurmd, slurm-client and munge)",
                missing.join(", ")
            );
            return;
        }
    };
    let started = Instant::now();
    let dir = temp();
    let reference_png = dir.join("reference.png");
    let whole = reference(&reference_png);
    let mut cluster = Cluster::start(&dir, programs);
    println!(
        "cluster up in {:.1} s: node {} with {} CPUs",
        started.elapsed().as_secs_f64(),
        cluster.node,
        cluster.cpus
    );
    let minute = Duration::from_secs(60);

    // One worker a task, so that a task's two items end one after the other and the test can
    // requeue it between them.
    let out = dir.join("sweep");
    let (array, merge) = cluster.submit(&out, Some("1"));
    let task = |i: usize| format!("{array}_{i}");
    let lines = |i: usize| out.join(format!("shard-{i}.jsonl"));
    let log = |i: usize| read(&out.join(format!("slurm-{array}_{i}.out")));

    // The node goes down while the tasks run (both, on a node of 2 CPUs or more): they are
    // killed and requeued; once the node is resumed they run again.
    let together = cluster.cpus.min(2) as usize;
    let running: Vec<usize> = cluster.until("the tasks running", minute, || {
        let running: Vec<usize> = (0..2)
            .filter(|&i| cluster.job(&task(i)).is_some_and(|j| j.state == "RUNNING"))
            .collect();
        (running.len() == together).then_some(running)
    });
    let n = format!("nodename={}", cluster.node);
    cluster.ok(
        "scontrol",
        &["update", &n, "state=down", "reason=taskmap-test"],
    );
    cluster.until("the tasks requeued by the node's failure", minute, || {
        running
            .iter()
            .all(|&i| {
                cluster
                    .job(&task(i))
                    .is_some_and(|j| j.state == "PENDING" && j.restarts == 1)
            })
            .then_some(())
    });
    assert!(
        cluster.node_state().starts_with("down"),
        "{}",
        cluster.summary()
    );
    cluster.ok("scontrol", &["update", &n, "state=resume"]);

    // Shard 0 is requeued once its first item is written and while its second runs: it runs
    // again, only the second.
    let written = cluster.until("shard 0 written its first item", minute, || {
        let written = complete_lines(&lines(0));
        (written > 0).then_some(written)
    });
    cluster.ok("scontrol", &["requeue", &task(0)]);
    assert_eq!(
        written,
        1,
        "shard 0 wrote both items before the requeue{}",
        cluster.summary()
    );
    let merged = cluster.until("the merge ended", 2 * minute, || {
        cluster.job(&merge).filter(Job::ended)
    });
    let whole = whole.wait_with_output().expect("the reference ran");
    println!(
        "sweep merged {:.1} s after the start",
        started.elapsed().as_secs_f64()
    );

    for i in 0..2 {
        let (job, log) = (cluster.known(&task(i)), log(i));
        let down = running.contains(&i);
        assert_eq!(
            (job.state.as_str(), job.restarts),
            ("COMPLETED", u32::from(down) + u32::from(i == 0)),
            "task {i}: {job:?}\n{log}"
        );
        assert_eq!(
            log.contains("DUE TO NODE FAILURE"),
            down,
            "task {i}:\n{log}"
        );
        let last = log.lines().last().unwrap_or_default();
        let resumed = [
            "2 items, 1 run now, 1 already in",
            "2 items, 2 run now, 0 already in",
        ][i];
        assert!(
            last.starts_with(&format!("table reuse, shard {i}/2: {resumed}")),
            "task {i} ran again only what its file lacked:\n{log}"
        );
        println!("task {i}: {} restarts, then: {last}", job.restarts);
    }
    assert!(log(0).contains("DUE TO JOB REQUEUE"), "{}", log(0));

    // The merge is the unsharded run's table, plot and exit code.
    let expected_exit = match whole.status.code() {
        Some(0) => ("COMPLETED", "0:0"),
        Some(1) => ("FAILED", "1:0"),
        other => panic!("the reference: exit {other:?}: {}", text(&whole.stderr)),
    };
    assert_eq!(
        (merged.state.as_str(), merged.exit.as_str()),
        expected_exit,
        "{}",
        read(&out.join(format!("merge-{merge}.out")))
    );
    let table = read(&out.join("table.txt"));
    let (body, timing) = body_and_timing(&text(&whole.stdout));
    let (merged_body, merged_timing) = body_and_timing(&table);
    assert_eq!(merged_body, body);
    assert!(timing.starts_with("4 runs on 1 workers in "), "{timing}");
    assert!(
        merged_timing.starts_with("4 runs from 2 shards in "),
        "{merged_timing}"
    );
    assert!(
        body.contains("stacking") && body.contains("circular_orbit"),
        "{body}"
    );
    assert_eq!(
        std::fs::read(out.join("plot.png")).ok(),
        std::fs::read(&reference_png).ok(),
        "the same plot"
    );

    // A second submission whose shard 1 is killed for good (as the kernel's OOM killer would):
    // shard 0 finished before (its file is the first sweep's). The tasks take the default
    // CPUs, which must fit the node: 4 would pend forever on 2 CPUs (PartitionConfig).
    let lost = dir.join("lost");
    std::fs::create_dir_all(&lost).expect("a folder");
    std::fs::copy(lines(0), lost.join("shard-0.jsonl")).expect("shard 0's file copied");
    let (array, merge) = cluster.submit(&lost, None);
    let task1 = format!("{array}_1");
    let pid = cluster.until("shard 1's taskmap running", minute, || {
        let job = cluster.job(&task1);
        if let Some(j) = &job {
            assert_ne!(j.reason, "PartitionConfig", "{j:?}{}", cluster.summary());
        }
        taskmap_writing(&lost.join("shard-1.jsonl"))
    });
    signal(pid, "KILL");
    let killed = Instant::now();
    let failed = cluster.until("the merge after the lost task ended", minute, || {
        cluster.job(&merge).filter(Job::ended)
    });
    let took = killed.elapsed();
    let job = cluster.known(&task1);
    assert_eq!((job.state.as_str(), job.restarts), ("FAILED", 0), "{job:?}");
    assert_eq!(
        job.cpus_per_task,
        cluster.cpus.min(4).to_string(),
        "the default CPUs a task: {job:?}"
    );
    let merge_log = read(&lost.join(format!("merge-{merge}.out")));
    assert_eq!(
        (failed.state.as_str(), failed.exit.as_str()),
        ("FAILED", "2:0"),
        "{merge_log}"
    );
    assert!(
        merge_log.contains(
            "error: missing 2 of 4 items: stacking/seed1, circular_orbit/seed1 (was a shard's file left out, or a shard not finished?)"
        ),
        "{merge_log}"
    );
    assert_eq!(
        read(&lost.join("table.txt")),
        "",
        "no table, not a short one"
    );
    assert!(took < minute, "{took:?}");
    println!(
        "lost task killed: the merge failed naming its items {:.1} s later (task {}, merge {})",
        took.as_secs_f64(),
        job.exit,
        failed.exit
    );

    let left = cluster.stop();
    assert!(left.is_empty(), "still running: {left:?}");
    let folder = dir.display().to_string();
    let daemons: Vec<_> = (cluster.daemons.iter())
        .filter(|(_, p)| mentions(*p, &folder))
        .collect();
    assert!(daemons.is_empty(), "daemons still running: {daemons:?}");
    println!("all in {:.1} s", started.elapsed().as_secs_f64());
}
