//! Entities and bindings: topology entity ids mapped to catalog entries, and subject or
//! reference bindings resolved to a catalog feature and its primitive kind.

use std::collections::HashMap;

use serde_json::Value;

use super::{ResolvedBinding, Validator};
use crate::catalog::CatalogEntity;
use crate::diagnostic::Diagnostic;

impl Validator<'_> {
    /// Returns entity id → catalog name.
    pub(super) fn entities(&mut self, value: &Value) -> HashMap<String, String> {
        let mut out = HashMap::new();
        let Some(list) = self.array(value, "/entities", "`entities`") else {
            return out;
        };
        if list.is_empty() {
            self.err("empty", "/entities", "a topology needs at least one entity");
        }
        for (i, e) in list.iter().enumerate() {
            let at = format!("/entities/{i}");
            let Some(m) = self.object(e, &at, "an entity") else {
                continue;
            };
            self.keys(m, &at, &["id", "ref"], &["id", "ref"], "an entity");
            let id = m
                .get("id")
                .and_then(|v| self.string(v, &format!("{at}/id"), "an entity id"));
            let r = m
                .get("ref")
                .and_then(|v| self.string(v, &format!("{at}/ref"), "an entity's catalog name"));
            if let Some(r) = r
                && !self.catalog.entities.contains_key(r)
            {
                let names: Vec<&str> = self.catalog.entities.keys().map(String::as_str).collect();
                let d = Diagnostic::error(
                    "unknown-catalog-entry",
                    format!("{at}/ref"),
                    format!("`{r}` is not in the `{}` catalog", self.catalog.scene),
                )
                .suggest(r, names.iter().copied());
                let d = if d.hint.is_none() {
                    d.hint(format!("catalog entries are {}", names.join(", ")))
                } else {
                    d
                };
                self.out.push(d);
            }
            if let (Some(id), Some(r)) = (id, r)
                && out.insert(id.to_string(), r.to_string()).is_some()
            {
                self.err(
                    "duplicate-id",
                    format!("{at}/id"),
                    format!("entity id `{id}` is used twice"),
                );
            }
        }
        out
    }

    pub(super) fn binding(
        &mut self,
        value: &Value,
        at: &str,
        entities: &HashMap<String, String>,
    ) -> Option<ResolvedBinding> {
        let m = self.object(value, at, "a binding")?;
        self.keys(m, at, &["entity", "feature"], &["entity"], "a binding");
        let entity = m
            .get("entity")
            .and_then(|v| self.string(v, &format!("{at}/entity"), "an entity id"))?;
        let Some(catalog_name) = entities.get(entity) else {
            let ids: Vec<&str> = entities.keys().map(String::as_str).collect();
            let d = Diagnostic::error(
                "unknown-entity",
                format!("{at}/entity"),
                format!("`{entity}` is not an entity of this topology"),
            )
            .suggest(entity, ids.iter().copied());
            self.out.push(d);
            return None;
        };
        let entry = self.catalog.entities.get(catalog_name)?;
        let feature = match m.get("feature") {
            None => None,
            Some(f) => Some(
                self.string(f, &format!("{at}/feature"), "a feature name")?
                    .to_string(),
            ),
        };
        if let Some(f) = &feature
            && !entry.features.contains_key(f)
        {
            self.unknown_feature(entry, entity, catalog_name, f, at);
            return None;
        }
        let kind = entry.feature_kind(feature.as_deref())?;
        Some(ResolvedBinding {
            entity: entity.to_string(),
            catalog: catalog_name.clone(),
            feature,
            kind,
        })
    }

    /// Reports a feature the catalog entry lacks, listing the features it has with their kinds.
    fn unknown_feature(
        &mut self,
        entry: &CatalogEntity,
        entity: &str,
        catalog_name: &str,
        f: &str,
        at: &str,
    ) {
        let names: Vec<&str> = entry.features.keys().map(String::as_str).collect();
        let listing: Vec<String> = entry
            .features
            .iter()
            .map(|(n, ft)| {
                format!(
                    "{n} ({})",
                    ft.primitive
                        .build()
                        .map(|p| p.kind().name())
                        .unwrap_or("invalid")
                )
            })
            .collect();
        let d = Diagnostic::error(
            "unknown-feature",
            format!("{at}/feature"),
            format!("`{catalog_name}` has no feature `{f}`"),
        )
        .suggest(f, names.iter().copied());
        let d = if d.hint.is_none() {
            d.hint(format!(
                "features of `{entity}`: {}",
                if listing.is_empty() {
                    "none".into()
                } else {
                    listing.join(", ")
                }
            ))
        } else {
            d
        };
        self.out.push(d);
    }
}
