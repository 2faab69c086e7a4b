//! The book in `docs/` and the README, checked without a network or the `mdbook` binary:
//!
//! - the generated pages (`docs/commands.md` from the CLI's own parser, `docs/schemas/*.json`
//!   from `taskmap schema`) are what the code renders now;
//! - every subcommand `taskmap --help` lists, at any depth, has its section in the reference;
//! - every relative link and `#anchor` in README.md and docs/**/*.md resolves inside the
//!   repository, and every chapter is in `docs/SUMMARY.md`;
//! - the README stays a front door (at most 150 lines).
//!
//! `TASKMAP_UPDATE_DOCS=1 cargo test -p taskmap --test integration current` rewrites the
//! generated pages.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};
use std::process::Command;

use clap::CommandFactory;

// Only the two tests that write, so the link checks do not read pages being rewritten.
const REGENERATE: &str = "TASKMAP_UPDATE_DOCS=1 cargo test -p taskmap --test integration current";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace root")
        .to_path_buf()
}

fn updating() -> bool {
    std::env::var_os("TASKMAP_UPDATE_DOCS").is_some_and(|v| v == "1")
}

/// Compares a generated page with its committed file, or writes it when updating.
fn check_generated(relative: &str, rendered: &str) {
    let path = root().join(relative);
    if updating() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, rendered).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != rendered {
        // The first differing line says what changed without printing a whole page.
        let (n, (was, now)) = committed
            .lines()
            .chain(std::iter::repeat("<end of file>"))
            .zip(rendered.lines().chain(std::iter::repeat("<end of file>")))
            .enumerate()
            .find(|(_, (a, b))| a != b)
            .expect("the texts differ");
        panic!(
            "{relative} is stale: line {} is\n  {was}\nbut the code renders\n  {now}\nregenerate with `{REGENERATE}`",
            n + 1
        );
    }
}

fn taskmap(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_taskmap"))
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "taskmap {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).expect("UTF-8")
}

/// The command reference as the parser renders it, behind a note that it is generated.
fn command_reference() -> String {
    let options = clap_markdown::MarkdownOptions::new()
        .title("Command reference".to_string())
        // The footer advertises the generator with a link outside the repository.
        .show_footer(false);
    let body = clap_markdown::help_markdown_custom::<taskmap::cli::Cli>(&options);
    format!(
        "<!-- Generated from the CLI's parser by taskmap/tests/docs.rs; do not edit.\n     \
         Regenerate with `{REGENERATE}`. -->\n\n{body}"
    )
}

#[test]
fn command_reference_is_current() {
    check_generated("docs/commands.md", &command_reference());
}

/// The subcommands a `--help` text lists under `Commands:` (clap's own `help` aside).
fn listed_subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| l.trim() != "Commands:")
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect()
}

#[test]
fn every_subcommand_in_help_is_in_the_reference() {
    let reference = std::fs::read_to_string(root().join("docs/commands.md")).unwrap();
    let mut missing = Vec::new();
    let mut seen = 0;
    // Walked through the binary's own help, not the parser the reference was made from, so a
    // command the generator skipped would be caught.
    let mut queue = vec![Vec::<String>::new()];
    while let Some(path) = queue.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        for sub in listed_subcommands(&taskmap(&args)) {
            let mut child = path.clone();
            child.push(sub);
            let heading = format!("## `taskmap {}`", child.join(" "));
            if !reference.lines().any(|l| l == heading) {
                missing.push(child.join(" "));
            }
            seen += 1;
            queue.push(child);
        }
    }
    // Today's tree has twenty-nine; a parse of `--help` that found none would pass vacuously.
    assert!(
        seen > 20,
        "only {seen} subcommands found in `taskmap --help`"
    );
    assert!(
        missing.is_empty(),
        "not in docs/commands.md: {missing:?}; regenerate with `{REGENERATE}`"
    );
}

/// The schema kinds `taskmap schema` accepts, from its parser.
fn schema_kinds() -> Vec<String> {
    let cli = taskmap::cli::Cli::command();
    let schema = cli.find_subcommand("schema").expect("a `schema` command");
    let which = schema
        .get_positionals()
        .next()
        .expect("the schema's kind argument");
    which
        .get_possible_values()
        .iter()
        .map(|v| v.get_name().to_string())
        .collect()
}

#[test]
fn published_schemas_are_current() {
    let kinds = schema_kinds();
    assert!(kinds.len() >= 2, "schema kinds: {kinds:?}");
    for kind in &kinds {
        let text = taskmap(&["schema", kind]);
        serde_json::from_str::<serde_json::Value>(&text).expect("a schema is JSON");
        check_generated(&format!("docs/schemas/{kind}.schema.json"), &text);
    }
    if updating() {
        return;
    }
    // A kind that was removed leaves no page behind.
    let expected: BTreeSet<String> = kinds.iter().map(|k| format!("{k}.schema.json")).collect();
    let present: BTreeSet<String> = std::fs::read_dir(root().join("docs/schemas"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        present, expected,
        "docs/schemas/; regenerate with `{REGENERATE}`"
    );
}

/// README.md and every Markdown file under docs/, relative to the root.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let mut out = vec![root().join("README.md")];
    walk(&root().join("docs"), &mut out);
    out.sort();
    out
}

/// A Markdown text with fenced code blocks and inline code spans blanked out, so that
/// brackets and `#` in code are neither links nor headings.
fn prose(text: &str) -> Vec<String> {
    let mut fence: Option<String> = None;
    let mut lines = Vec::new();
    for line in text.lines() {
        let trimmed = line.trim_start();
        let marker: String = trimmed
            .chars()
            .take_while(|&c| c == '`' || c == '~')
            .collect();
        match &fence {
            Some(open) => {
                if trimmed.starts_with(open.as_str()) && trimmed.trim_end() == marker {
                    fence = None;
                }
                lines.push(String::new());
                continue;
            }
            None if marker.len() >= 3 => {
                fence = Some(marker);
                lines.push(String::new());
                continue;
            }
            None => {}
        }
        lines.push(strip_code_spans(line));
    }
    lines
}

/// Replaces each inline code span (a run of n backticks to the next run of exactly n) by a
/// space; an unmatched run stays literal text.
fn strip_code_spans(line: &str) -> String {
    let chars: Vec<char> = line.chars().collect();
    let run = |at: usize| chars[at..].iter().take_while(|&&c| c == '`').count();
    let mut out = String::new();
    let mut i = 0;
    while i < chars.len() {
        if chars[i] != '`' {
            out.push(chars[i]);
            i += 1;
            continue;
        }
        let n = run(i);
        let mut j = i + n;
        let mut close = None;
        while j < chars.len() {
            if chars[j] == '`' {
                let m = run(j);
                if m == n {
                    close = Some(j + m);
                    break;
                }
                j += m;
            } else {
                j += 1;
            }
        }
        match close {
            Some(end) => {
                out.push(' ');
                i = end;
            }
            None => {
                out.extend(&chars[i..i + n]);
                i += n;
            }
        }
    }
    out
}

/// The anchor GitHub and mdBook give a heading: lower case, letters, digits, `-` and `_`
/// kept, spaces to `-`, everything else dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The visible text of a heading's Markdown: code spans keep their text, links their label.
fn heading_text(raw: &str) -> String {
    let mut text = String::new();
    let mut chars = raw.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '`' | '*' => {}
            '[' => {}
            ']' if chars.peek() == Some(&'(') => {
                for c in chars.by_ref() {
                    if c == ')' {
                        break;
                    }
                }
            }
            c => text.push(c),
        }
    }
    text
}

/// Every anchor a page defines: its headings' slugs (repeats numbered `-1`, `-2` as both
/// renderers do) and explicit `<a id="…">` / `<a name="…">`.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = BTreeSet::new();
    let mut in_fence = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("```") || trimmed.starts_with("~~~") {
            in_fence = !in_fence;
            continue;
        }
        if in_fence {
            continue;
        }
        for key in ["id=\"", "name=\""] {
            let mut rest = line;
            while let Some(at) = rest.find(key) {
                rest = &rest[at + key.len()..];
                if let Some(end) = rest.find('"') {
                    out.insert(rest[..end].to_string());
                }
            }
        }
        let hashes = trimmed.chars().take_while(|&c| c == '#').count();
        if (1..=6).contains(&hashes) && trimmed[hashes..].starts_with(' ') {
            let base = slug(&heading_text(&trimmed[hashes..]));
            let n = seen.entry(base.clone()).or_default();
            out.insert(if *n == 0 {
                base.clone()
            } else {
                format!("{base}-{n}")
            });
            *n += 1;
        }
    }
    out
}

/// The targets of inline links `[label](target)` and reference definitions `[x]: target`
/// in a page's prose, with their line numbers.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in prose(text).iter().enumerate() {
        let mut rest = line.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let end = after.find(')').unwrap_or(after.len());
            // A title (`[x](path "title")`) follows the target after a space.
            let target = after[..end].split_whitespace().next().unwrap_or("");
            out.push((n + 1, target.to_string()));
            rest = &after[end..];
        }
        let trimmed = line.trim_start();
        if trimmed.starts_with('[')
            && let Some(at) = trimmed.find("]: ")
        {
            out.push((n + 1, trimmed[at + 3..].trim().to_string()));
        }
    }
    out
}

/// `base/relative` with `.` and `..` folded; `None` when it climbs above the root.
fn resolve(base: &Path, relative: &str) -> Option<PathBuf> {
    let mut parts: Vec<Component> = base.components().collect();
    for c in Path::new(relative).components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            c => parts.push(c),
        }
    }
    Some(parts.iter().collect())
}

#[test]
fn every_link_and_anchor_resolves() {
    let root = root();
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let from = page.strip_prefix(&root).unwrap().to_path_buf();
        for (line, target) in links(&text) {
            checked += 1;
            let at = format!("{}:{line}: {target}", from.display());
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                // Outside the repository nothing can be checked offline, so nothing points there.
                broken.push(format!("{at} (not a relative link)"));
                continue;
            }
            let (file, anchor) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (target.as_str(), None),
            };
            let resolved = if file.is_empty() {
                Some(from.clone())
            } else {
                resolve(from.parent().unwrap(), file)
            };
            let Some(resolved) = resolved else {
                broken.push(format!("{at} (outside the repository)"));
                continue;
            };
            let full = root.join(&resolved);
            if !full.exists() {
                broken.push(format!("{at} (no such file)"));
                continue;
            }
            if let Some(anchor) = anchor {
                let target_text = std::fs::read_to_string(&full).unwrap_or_default();
                if !anchors(&target_text).contains(anchor) {
                    broken.push(format!("{at} (no heading with anchor `{anchor}`)"));
                }
            }
        }
    }
    assert!(checked > 100, "only {checked} links found");
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn every_chapter_is_in_the_summary() {
    let docs = root().join("docs");
    let summary = std::fs::read_to_string(docs.join("SUMMARY.md")).unwrap();
    let listed: BTreeSet<PathBuf> = links(&summary)
        .into_iter()
        .map(|(_, t)| docs.join(t.split('#').next().unwrap()))
        .collect();
    let unlisted: Vec<String> = pages()
        .into_iter()
        .filter(|p| p.starts_with(&docs) && !p.ends_with("SUMMARY.md") && !listed.contains(p))
        .map(|p| p.display().to_string())
        .collect();
    assert!(
        unlisted.is_empty(),
        "chapters not in docs/SUMMARY.md: {unlisted:?}"
    );
}

#[test]
fn the_readme_is_a_front_door() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines = readme.lines().count();
    assert!(
        lines <= 150,
        "README.md has {lines} lines; details belong in docs/"
    );
}

// The checker's own rules, on texts whose answer is known.
#[test]
fn the_checker_reads_markdown_as_the_renderers_do() {
    assert_eq!(
        slug("The verdict: what it asks"),
        "the-verdict-what-it-asks"
    );
    assert_eq!(heading_text("`taskmap forms list`"), "taskmap forms list");
    assert_eq!(slug(&heading_text("`taskmap e1 run`")), "taskmap-e1-run");
    assert_eq!(slug("Table IV / V — E3"), "table-iv--v--e3");
    let page = "# A\n## A\n```\n# not a heading\n```\n<a id=\"x\"></a>\n";
    assert_eq!(
        anchors(page),
        ["a", "a-1", "x"].map(String::from).into_iter().collect()
    );
    let text = "see [a](b.md#c) and `[not](a link)`\n```\n[no](link)\n```\n[r]: d.md\n";
    assert_eq!(
        links(text),
        vec![(1, "b.md#c".to_string()), (5, "d.md".to_string())]
    );
    assert_eq!(
        resolve(Path::new("docs"), "../README.md"),
        Some("README.md".into())
    );
    assert_eq!(resolve(Path::new("docs"), "../../x"), None);
}
