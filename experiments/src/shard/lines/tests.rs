use super::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Params {
    n: usize,
}

fn keys(p: &Params) -> Vec<String> {
    (0..p.n).map(|i| format!("item{i}")).collect()
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskmap-lines-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs shard `shard` of a sweep of `n` items whose result is the item's square.
fn shard(path: &Path, shard: &str, n: usize) -> Run<u64> {
    let p = Params { n };
    let mut run = Run::open(
        "squares",
        &p,
        keys(&p),
        Shard::parse(shard).unwrap(),
        Some(path),
    )
    .unwrap();
    run.execute(&|i| (i * i) as u64).unwrap();
    run
}

fn merged(files: &[PathBuf]) -> Result<Vec<u64>, String> {
    read(files)?.merge::<Params, u64>(keys).map(|m| m.results)
}

#[test]
fn shards_merge_into_the_whole_sweep_in_its_order() {
    let d = dir("merge");
    let files: Vec<PathBuf> = (0..3).map(|i| d.join(format!("shard-{i}.jsonl"))).collect();
    for (i, f) in files.iter().enumerate() {
        let run = shard(f, &format!("{i}/3"), 8);
        assert_eq!(run.ran(), run.owned());
    }
    let whole: Vec<u64> = (0..8).map(|i| (i * i) as u64).collect();
    assert_eq!(merged(&files).unwrap(), whole);
    // A folder stands for its files; the order of files does not matter.
    assert_eq!(
        merged(&super::files(std::slice::from_ref(&d)).unwrap()).unwrap(),
        whole
    );
    let mut reversed = files.clone();
    reversed.reverse();
    let m = read(&reversed).unwrap().merge::<Params, u64>(keys).unwrap();
    assert_eq!((m.results, m.shards), (whole, 3));
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn a_shard_run_again_runs_only_what_its_file_lacks() {
    let d = dir("resume");
    let f = d.join("shard.jsonl");
    assert_eq!(shard(&f, "0/2", 10).ran(), 5);
    let again = shard(&f, "0/2", 10);
    assert_eq!((again.ran(), again.resumed()), (0, 5));
    // A line cut off mid-write is dropped, and its item run again.
    let text = std::fs::read_to_string(&f).unwrap();
    std::fs::write(&f, &text[..text.len() - 10]).unwrap();
    let e = merged(std::slice::from_ref(&f)).unwrap_err();
    assert!(e.contains("cut off"), "{e}");
    let again = shard(&f, "0/2", 10);
    assert_eq!((again.ran(), again.resumed()), (1, 4));
    assert_eq!(std::fs::read_to_string(&f).unwrap().lines().count(), 5);
    // The whole sweep (one shard) in the same file runs the other shard's items.
    let p = Params { n: 10 };
    let mut whole = Run::open("squares", &p, keys(&p), Shard::WHOLE, Some(&f)).unwrap();
    assert_eq!(whole.pending(), [1, 3, 5, 7, 9]);
    whole.execute(&|i| (i * i) as u64).unwrap();
    assert_eq!(whole.whole().unwrap()[9], 81);
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn a_file_of_another_sweep_or_shard_is_refused() {
    let d = dir("refuse");
    let f = d.join("shard.jsonl");
    shard(&f, "1/2", 4);
    let other = |sweep: &'static str, n: usize, s: &str| {
        let p = Params { n };
        Run::<u64>::open(sweep, &p, keys(&p), Shard::parse(s).unwrap(), Some(&f))
            .err()
            .unwrap()
    };
    assert!(other("cubes", 4, "1/2").contains("another sweep (squares"));
    assert!(other("squares", 5, "1/2").contains(r#"another sweep (squares with {"n":4})"#));
    assert!(other("squares", 4, "0/2").contains("not shard 0/2's"));
    std::fs::write(&f, "{not json\n\n").unwrap();
    assert!(other("squares", 4, "1/2").contains("not a line of a taskmap sweep"));
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn merge_names_missing_duplicated_and_foreign_items() {
    let d = dir("names");
    let f: Vec<PathBuf> = (0..3).map(|i| d.join(format!("{i}.jsonl"))).collect();
    shard(&f[0], "0/2", 6);
    shard(&f[1], "1/2", 6);
    let e = merged(&f[..1]).unwrap_err();
    assert_eq!(
        e,
        "missing 3 of 6 items: item1, item3, item5 (was a shard's file left out, or a shard not finished?)"
    );
    let e = merged(&[f[0].clone(), f[1].clone(), f[0].clone()]).unwrap_err();
    assert!(e.starts_with("3 item(s) appear twice: item0 ("), "{e}");
    shard(&f[2], "0/1", 7);
    let e = merged(&f).unwrap_err();
    assert!(e.contains(r#"has parameters {"n":7} but"#), "{e}");
    let p = Params { n: 6 };
    std::fs::remove_file(&f[2]).unwrap();
    let mut cubes = Run::open("cubes", &p, keys(&p), Shard::WHOLE, Some(&f[2])).unwrap();
    cubes.execute(&|i| (i * i * i) as u64).unwrap();
    let e = merged(&f).unwrap_err();
    assert!(
        e.contains("is of `cubes` but") && e.contains("of `squares`"),
        "{e}"
    );
    let e = read(&[d.join("none.jsonl")]).err().unwrap();
    assert!(e.starts_with("cannot read"), "{e}");
    std::fs::remove_dir_all(d).ok();
}
