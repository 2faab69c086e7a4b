//! The layering ARCHITECTURE.md draws is the one Cargo builds: the workspace crates'
//! dependencies (from `cargo metadata`) point one way, the planner needs no controller or
//! simulator, only what compiles `.rel` files depends on the compiler, within each crate no
//! two source files import each other, and every file in a `tests` folder is compiled.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `cargo metadata` of the workspace's own packages.
fn metadata() -> serde_json::Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn packages(meta: &serde_json::Value) -> &[serde_json::Value] {
    meta["packages"].as_array().unwrap()
}

/// Each workspace crate's normal (not dev or build) dependencies on workspace crates.
fn workspace_dependencies() -> BTreeMap<String, BTreeSet<String>> {
    let meta = metadata();
    packages(&meta)
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|d| d["path"].is_string() && d["kind"].is_null())
                .map(|d| d["name"].as_str().unwrap().to_string())
                .collect();
            (p["name"].as_str().unwrap().to_string(), deps)
        })
        .collect()
}

/// The workspace's crates in the map's order, bottom first: (package, folder).
const MAP: [(&str, &str); 12] = [
    ("robots", "robots"),
    ("relations-core", "relations-core"),
    ("relations-dsl", "relations-dsl"),
    ("taskmap-macros", "macros"),
    ("relations", "relations"),
    ("semantics", "semantics"),
    ("runtime", "runtime"),
    ("planner", "planner"),
    ("sim", "sim"),
    ("fci", "fci"),
    ("experiments", "experiments"),
    ("taskmap", "taskmap"),
];

fn closure(deps: &BTreeMap<String, BTreeSet<String>>, from: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from.to_string()];
    while let Some(c) = stack.pop() {
        for d in deps.get(&c).into_iter().flatten() {
            if seen.insert(d.clone()) {
                stack.push(d.clone());
            }
        }
    }
    seen
}

#[test]
fn crates_depend_one_way_as_the_map_draws() {
    let deps = workspace_dependencies();
    // A crate may depend only on crates before it in the map.
    let order: Vec<&str> = MAP.iter().map(|(package, _)| *package).collect();
    for (i, name) in order.iter().enumerate() {
        let below: BTreeSet<&str> = order[..i].iter().copied().collect();
        for d in &deps[*name] {
            assert!(
                below.contains(d.as_str()),
                "`{name}` depends on `{d}`, which the map puts above it"
            );
        }
    }
    let planner = closure(&deps, "planner");
    for controller in ["runtime", "sim", "fci", "experiments", "taskmap"] {
        assert!(
            !planner.contains(controller),
            "the planner needs the front end only, but its tree holds `{controller}`: {planner:?}"
        );
    }
    let on_compiler: BTreeSet<&str> = deps
        .iter()
        .filter(|(_, d)| d.contains("relations-dsl"))
        .map(|(n, _)| n.as_str())
        .collect();
    // The macro, the run-time forms behind `forms check`, the binary's `forms` commands and
    // the cross-crate tests of generated code.
    let allowed = BTreeSet::from(["taskmap-macros", "relations", "taskmap", "taskmap-tests"]);
    assert!(
        on_compiler.is_subset(&allowed),
        "only what compiles `.rel` files may depend on the compiler: {on_compiler:?}"
    );
}

/// The module path of a source file under `src` (`validate/mod.rs` → `validate`).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The modules a file names through `crate::…` or `super::…`, resolved to the longest module
/// path that is a file of the crate.
fn imports(text: &str, me: &[String], modules: &BTreeSet<Vec<String>>) -> BTreeSet<Vec<String>> {
    let mut out = BTreeSet::new();
    for (start, prefix) in text
        .match_indices("crate::")
        .map(|(i, _)| (i, "crate::"))
        .chain(text.match_indices("super::").map(|(i, _)| (i, "super::")))
    {
        // `super::super::` is read once, from its first `super`.
        if prefix == "super::" && text[..start].ends_with("super::") {
            continue;
        }
        let mut base: Vec<String> = if prefix == "crate::" {
            Vec::new()
        } else {
            me[..me.len().saturating_sub(1)].to_vec()
        };
        let rest = &text[start + prefix.len()..];
        let path: Vec<&str> = rest
            .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .next()
            .unwrap_or_default()
            .split("::")
            .filter(|s| !s.is_empty())
            .collect();
        let mut path = path.into_iter().peekable();
        while path.peek() == Some(&"super") {
            path.next();
            base.pop();
        }
        let mut best = None;
        let mut candidate = base.clone();
        for part in path {
            candidate.push(part.to_string());
            if modules.contains(&candidate) {
                best = Some(candidate.clone());
            }
        }
        if let Some(m) = best {
            out.insert(m);
        }
    }
    out
}

#[test]
fn no_two_source_files_of_a_crate_import_each_other() {
    let mut pairs = Vec::new();
    for (_, krate) in MAP {
        let src = root().join(krate).join("src");
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
        let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
        for f in &files {
            let me = module_of(&src, f);
            // Comments name modules in prose and doc links; only code imports.
            let text: String = std::fs::read_to_string(f)
                .unwrap()
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n");
            edges.insert(me.clone(), imports(&text, &me, &modules));
        }
        for (a, targets) in &edges {
            for b in targets {
                // A parent declares its children; a child reading its parent is the module
                // tree, not a cycle between peers.
                if a >= b || a.starts_with(b) || b.starts_with(a) {
                    continue;
                }
                if edges.get(b).is_some_and(|t| t.contains(a)) {
                    pairs.push(format!("{krate}: {} ↔ {}", a.join("::"), b.join("::")));
                }
            }
        }
    }
    assert!(pairs.is_empty(), "files that import each other: {pairs:#?}");
}

/// The modules a test binary's root declares (`mod stacking;`).
fn declared_modules(root_file: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(root_file)
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().strip_prefix("mod ")?.strip_suffix(';'))
        .map(str::to_string)
        .collect()
}

#[test]
fn every_file_in_a_tests_folder_is_compiled() {
    // The crates list their test binaries (`autotests = false`), so a file that is neither a
    // binary nor a module of one would never run, silently.
    let meta = metadata();
    let mut stray = Vec::new();
    for package in packages(&meta) {
        let manifest = PathBuf::from(package["manifest_path"].as_str().unwrap());
        let tests = manifest.parent().unwrap().join("tests");
        let Ok(entries) = std::fs::read_dir(&tests) else {
            continue;
        };
        let roots: Vec<PathBuf> = package["targets"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["kind"].as_array().unwrap().iter().any(|k| k == "test"))
            .map(|t| PathBuf::from(t["src_path"].as_str().unwrap()))
            .collect();
        let modules: BTreeSet<String> = roots.iter().flat_map(|r| declared_modules(r)).collect();
        for entry in entries {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "rs") || roots.contains(&path) {
                continue;
            }
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            if !modules.contains(&stem) {
                stray.push(path.display().to_string());
            }
        }
    }
    assert!(
        stray.is_empty(),
        "test files no test binary compiles (add `mod …;` to the crate's tests/main.rs): {stray:#?}"
    );
}
