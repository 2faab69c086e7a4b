//! A folder of `.rel` files compiled together: each file one form named by the file, derived
//! forms resolved against their bases in the same folder, and the registrations of all of them
//! checked against each other (one signature, one form). The folder macro emits a library;
//! `taskmap forms check` loads one at run time.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::Compiled;
use crate::ast::Header;
use crate::diagnostic::{Diagnostic, Diagnostics, Span, snippet};
use crate::kind::Kind;
use crate::vocabulary::RelationType;

/// One file of the folder.
#[derive(Clone, Debug)]
pub struct Entry {
    /// The file stem, which is the form's name.
    pub name: String,
    /// The file.
    pub path: PathBuf,
    /// Its text.
    pub source: String,
    /// The compiled form, or what is wrong with the file.
    pub result: Result<Compiled, Diagnostics>,
}

/// The signature a registration claims: relation type, operand kinds and mode.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Signature {
    /// The relation type.
    pub relation: RelationType,
    /// The subject's kind.
    pub subject: Kind,
    /// The reference's kind.
    pub reference: Kind,
    /// The alignment condition, for types that select by mode.
    pub mode: Option<String>,
}

impl std::fmt::Display for Signature {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {}–{}",
            self.relation.name(),
            self.subject.name(),
            self.reference.name()
        )?;
        if let Some(m) = &self.mode {
            write!(f, " mode {m}")?;
        }
        Ok(())
    }
}

/// Two files claiming one signature.
#[derive(Clone, Debug)]
pub struct Conflict {
    /// The signature.
    pub signature: Signature,
    /// The entry and span of the first claim (in file order).
    pub first: (usize, Span),
    /// The entry and span of the second.
    pub second: (usize, Span),
}

/// Every form of a folder.
#[derive(Clone, Debug, Default)]
pub struct Library {
    /// The files, sorted by name.
    pub entries: Vec<Entry>,
    /// Signatures claimed by two files.
    pub conflicts: Vec<Conflict>,
}

impl Library {
    /// Reads and compiles every `.rel` file of `dir`.
    pub fn load(dir: &Path) -> Result<Library, String> {
        let listing = std::fs::read_dir(dir)
            .map_err(|e| format!("cannot read the forms folder `{}`: {e}", dir.display()))?;
        let mut files = Vec::new();
        for entry in listing {
            let path = entry
                .map_err(|e| format!("cannot list `{}`: {e}", dir.display()))?
                .path();
            if path.extension().is_some_and(|e| e == "rel") {
                let source = std::fs::read_to_string(&path)
                    .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
                files.push((path, source));
            }
        }
        Ok(Library::from_files(files))
    }

    /// Compiles the given files (path, text) as one folder.
    pub fn from_files(mut files: Vec<(PathBuf, String)>) -> Library {
        files.sort();
        let mut entries: Vec<Entry> = files
            .into_iter()
            .map(|(path, source)| Entry {
                name: stem(&path),
                path,
                source,
                result: Err(Diagnostics::default()),
            })
            .collect();
        // Forms with their own map first, so derived forms find their bases compiled.
        let derived: Vec<bool> = entries
            .iter()
            .map(|e| {
                crate::parser::parse(&e.source)
                    .is_ok_and(|f| matches!(f.header, Header::Derived(_)))
            })
            .collect();
        for pass in [false, true] {
            for i in 0..entries.len() {
                if derived[i] != pass {
                    continue;
                }
                let result = {
                    let bases = |name: &str| base_in(&entries, name);
                    crate::compile_with(&entries[i].source, &bases)
                };
                entries[i].result = result.and_then(|c| named_by_file(&entries[i], c));
            }
        }
        let conflicts = conflicts(&entries);
        Library { entries, conflicts }
    }

    /// Whether every file compiled and no signature is claimed twice.
    pub fn is_ok(&self) -> bool {
        self.conflicts.is_empty() && self.entries.iter().all(|e| e.result.is_ok())
    }

    /// The entry of a form.
    pub fn find(&self, name: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.name == name)
    }

    /// Every diagnostic, rendered with paths shown as `shown_dir/NAME.rel`.
    pub fn render_errors(&self, shown_dir: &str) -> String {
        let shown = |e: &Entry| format!("{shown_dir}/{}.rel", e.name);
        let mut out: Vec<String> = self
            .entries
            .iter()
            .filter_map(|e| {
                e.result
                    .as_ref()
                    .err()
                    .map(|d| d.render(&shown(e), &e.source))
            })
            .collect();
        for c in &self.conflicts {
            let (a, b) = (&self.entries[c.first.0], &self.entries[c.second.0]);
            out.push(format!(
                "error: {} is registered by two forms, `{}` and `{}`\n{}\n{}\n = note: a signature selects one form: remove one registration, or register the other under another mode",
                c.signature,
                a.name,
                b.name,
                snippet(c.first.1, "registered here", &shown(a), &a.source),
                snippet(c.second.1, "and here", &shown(b), &b.source),
            ));
        }
        out.join("\n\n")
    }
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn base_in(entries: &[Entry], name: &str) -> Result<Compiled, String> {
    match entries.iter().find(|e| e.name == name) {
        None => Err(format!("there is no `{name}.rel` in this folder")),
        Some(e) => e
            .result
            .clone()
            .map_err(|_| format!("`{name}.rel` does not compile")),
    }
}

/// The base `NAME.rel` beside a single form expanded on its own.
pub fn sibling(dir: Option<&Path>, name: &str) -> Result<Compiled, String> {
    let path = dir
        .ok_or("the form's folder is unknown")?
        .join(format!("{name}.rel"));
    let source = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    crate::compile(&source).map_err(|_| format!("`{}` does not compile", path.display()))
}

fn named_by_file(entry: &Entry, compiled: Compiled) -> Result<Compiled, Diagnostics> {
    if compiled.ir.name == entry.name {
        return Ok(compiled);
    }
    let span = crate::parser::parse(&entry.source)
        .map(|f| f.name.span)
        .unwrap_or_default();
    Err(Diagnostic::new(
        span,
        format!(
            "the form in `{}.rel` is named `{}`: a form is named by its file",
            entry.name, compiled.ir.name
        ),
        format!("expected `{}`", entry.name),
    )
    .with_note("rename the file or the form")
    .into())
}

fn conflicts(entries: &[Entry]) -> Vec<Conflict> {
    let mut claimed: BTreeMap<Signature, (usize, Span)> = BTreeMap::new();
    let mut out = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        let Ok(c) = &e.result else { continue };
        for r in &c.ir.registrations {
            let signature = Signature {
                relation: r.relation,
                subject: c.ir.subject.1,
                reference: c.ir.reference.1,
                mode: r.mode.clone(),
            };
            match claimed.get(&signature) {
                Some(&first) => out.push(Conflict {
                    signature,
                    first,
                    second: (i, r.span),
                }),
                None => {
                    claimed.insert(signature, (i, r.span));
                }
            }
        }
    }
    out
}

/// The Rust type of a form: `line_coincidence` → `LineCoincidence`.
pub fn type_name(form: &str) -> String {
    form.split('_')
        .filter(|w| !w.is_empty())
        .map(|w| w[..1].to_uppercase() + &w[1..])
        .collect()
}

/// The static of a form's dynamic handle: `line_coincidence` → `LINE_COINCIDENCE`.
pub fn handle_name(form: &str) -> String {
    form.to_uppercase()
}
