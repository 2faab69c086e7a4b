//! Phases: phase names, the relations each activates, and relations no phase activates.

use std::collections::HashSet;

use serde_json::Value;

use super::Validator;
use crate::diagnostic::Diagnostic;

impl Validator<'_> {
    pub(super) fn phases(
        &mut self,
        value: &Value,
        relations: &[String],
    ) -> Vec<(String, Vec<usize>)> {
        let mut out = Vec::new();
        let Some(list) = self.array(value, "/phases", "`phases`") else {
            return out;
        };
        if list.is_empty() {
            self.err("empty", "/phases", "a topology needs at least one phase");
        }
        let mut names = HashSet::new();
        let mut used = HashSet::new();
        for (i, p) in list.iter().enumerate() {
            let at = format!("/phases/{i}");
            let Some(m) = self.object(p, &at, "a phase") else {
                continue;
            };
            self.keys(m, &at, &["name", "active"], &["name", "active"], "a phase");
            let name = m
                .get("name")
                .and_then(|v| self.string(v, &format!("{at}/name"), "a phase name"))
                .map(str::to_string);
            if let Some(n) = &name
                && !names.insert(n.clone())
            {
                self.err(
                    "duplicate-id",
                    format!("{at}/name"),
                    format!("phase name `{n}` is used twice"),
                );
            }
            let mut active = Vec::new();
            if let Some(a) = m
                .get("active")
                .and_then(|v| self.array(v, &format!("{at}/active"), "`active`"))
            {
                if a.is_empty() {
                    self.err(
                        "empty-phase",
                        format!("{at}/active"),
                        "a phase must activate at least one relation",
                    );
                }
                let mut here = HashSet::new();
                for (j, r) in a.iter().enumerate() {
                    let r_at = format!("{at}/active/{j}");
                    let Some(id) = self.string(r, &r_at, "a relation id") else {
                        continue;
                    };
                    match relations.iter().position(|x| x == id) {
                        Some(k) => {
                            if !here.insert(k) {
                                self.err(
                                    "duplicate-id",
                                    &r_at,
                                    format!("`{id}` is listed twice in this phase"),
                                );
                            }
                            used.insert(k);
                            active.push(k);
                        }
                        None => {
                            let d = Diagnostic::error(
                                "unknown-relation",
                                &r_at,
                                format!("no relation has id `{id}`"),
                            )
                            .suggest(id, relations.iter().map(String::as_str));
                            self.out.push(d);
                        }
                    }
                }
            }
            if let Some(n) = name {
                out.push((n, active));
            }
        }
        for (k, id) in relations.iter().enumerate() {
            if !used.contains(&k) {
                self.out.push(
                    Diagnostic::warning(
                        "never-active",
                        format!("/relations/{k}"),
                        format!("relation `{id}` is not active in any phase"),
                    )
                    .hint("add it to a phase or remove it"),
                );
            }
        }
        out
    }
}
