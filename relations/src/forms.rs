//! The registered relation forms: one per `.rel` file under `forms/`, each named from its
//! file (`line_coincidence.rel` → [`LineCoincidence`], its dynamic handle
//! [`LINE_COINCIDENCE`]), with [`forms`], [`visit_forms`] and the registry [`REGISTRY`]
//! generated from the files' `register` items. Nothing here is written by hand: adding a file
//! adds a form (see `docs/relation-forms.md`, "Adding a relation form").

crate::relation_forms!("forms");
