//! The relation compiler: `.rel` source → checked IR → symbolic CGA G(4,1) → symbolic
//! Jacobians and curvature → common-subexpression-eliminated straight-line program → Rust.
//!
//! In the map (`ARCHITECTURE.md`) it sits on `relations-core` (what generated code and the
//! runtime share: kinds, the vocabulary, fast trig, sampling), which it re-exports under the
//! same module names; `taskmap-macros` wraps it, and `relations` is what it generates. Nothing
//! else needs it but what compiles `.rel` files at run time (`taskmap forms check`).
//!
//! This crate is a plain library so every stage is testable without a proc-macro; the
//! `taskmap-macros` crate is a thin shim over [`expand`].
//!
//! ```
//! let source = r#"
//! /// Signed distance of a point above a plane.
//! form gap(S: Point, R: Plane) {
//!     output x = [point(S) | unit(plane(R))];
//!     sense equality;
//!     rank 1;
//!     preserves translate(plane(R)), rotate(all);
//!     complete |x[0]| < 1 mm;
//! }"#;
//! let compiled = relations_dsl::compile(source).expect("a valid form");
//! assert_eq!(compiled.ir.dim(), 1);
//! // A point 0.3 m above the plane z = 0.1 through the origin's neighbourhood.
//! let out = compiled.run(&relations_dsl::program::Inputs {
//!     subject: &[0.2, -0.4, 0.4],
//!     reference: &[0.0, 0.0, 0.1, 0.0, 0.0, 1.0],
//!     ..Default::default()
//! });
//! assert!((out.value[0] - 0.3).abs() < 1e-15);
//! // Moving the point vertically is observed; moving it sideways is not.
//! assert_eq!(out.jac_subject[0], [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
//!
//! // A wrong rank is refused with a diagnostic pointing at the number.
//! let wrong = source.replace("rank 1", "rank 2");
//! let err = relations_dsl::compile(&wrong).unwrap_err();
//! assert!(err.render("gap.rel", &wrong).contains("declared rank 2"));
//! ```

pub mod ast;
pub mod blade;
pub mod check;
pub mod compiled;
pub mod declare;
pub mod derivative;
pub mod diagnostic;
pub mod emit;
pub mod ir;
pub mod lexer;
pub mod library;
pub mod parser;
pub mod poly;
pub mod program;
pub mod proof;
pub mod reference;
pub mod symbolic;
pub mod units;

pub use relations_core::{fastmath, generator, kind, sample, spec, vocabulary};

pub use compiled::{Compiled, Outputs};
pub use diagnostic::{Diagnostic, Diagnostics, Span};
pub use library::Library;

/// Runs the whole pipeline on one `.rel` source: parse, check, build the symbolic task map,
/// differentiate, lower with CSE, and prove rank and null directions on generic samples.
/// A derived form (`form NAME = BASE`) needs its base: see [`compile_with`].
pub fn compile(source: &str) -> Result<Compiled, Diagnostics> {
    compile_with(source, &|base| {
        Err(format!(
            "`{base}` is compiled beside this form: expand the folder, or use `compile_with`"
        ))
    })
}

/// [`compile`], with `base(NAME)` giving the compiled form a derived form takes its map from
/// (or why there is none). A derived form shares its base's program: only its predicate,
/// registrations and behaviour are its own, so there is nothing new to prove.
pub fn compile_with(
    source: &str,
    base: &dyn Fn(&str) -> Result<Compiled, String>,
) -> Result<Compiled, Diagnostics> {
    let ast = parser::parse(source)?;
    if let ast::Header::Derived(name) = &ast.header {
        let found = base(&name.name).map_err(|why| {
            Diagnostic::new(
                name.span,
                format!("no form `{}` to take the map from", name.name),
                "unknown base form",
            )
            .with_note(why)
        })?;
        if let Some(grand) = &found.ir.base {
            return Err(Diagnostic::new(
                name.span,
                format!("`{}` itself takes its map from `{grand}`", name.name),
                "a base must define its map",
            )
            .with_note(format!("write `form {} = {grand}`", ast.name.name))
            .into());
        }
        let ir = declare::check_derived(&ast, source, &found.ir)?;
        return Ok(Compiled { ir, ..found });
    }
    let ir = check::check(&ast, source)?;
    let mut cas = poly::Cas::new();
    let symbols = symbolic::Symbols::declare(&mut cas, &ir);
    let derivatives = derivative::differentiate(&mut cas, &ir, &symbols);
    let compiled = Compiled::lower(ir, &cas, &symbols, &derivatives);
    proof::prove(&compiled)?;
    Ok(compiled)
}

/// Compiles a source and emits the `impl RelationForm` block for the type `name`, returning
/// it with the form's doc lines; `include_path` is the absolute path `include_str!` reads. A
/// derived form's base is read from the file `BASE.rel` beside it and its code is emitted in
/// full (the folder expansion, [`library`], shares it instead).
pub fn expand(
    name: &proc_macro2::Ident,
    source: &str,
    include_path: &str,
) -> Result<(Vec<String>, proc_macro2::TokenStream), Diagnostics> {
    let dir = std::path::Path::new(include_path).parent();
    let compiled = compile_with(source, &|base| library::sibling(dir, base))?;
    let mut tokens = emit::emit(&compiled, name, include_path, None);
    if let (Some(base), Some(dir)) = (&compiled.ir.base, dir) {
        // The base's file is read too; including it keeps Cargo watching it.
        let base = dir.join(format!("{base}.rel")).display().to_string();
        tokens.extend(quote::quote!(
            const _: &str = include_str!(#base);
        ));
    }
    Ok((compiled.ir.docs.clone(), tokens))
}
