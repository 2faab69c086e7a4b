//! `#[relation_form("forms/NAME.rel")]`: expands a relation form into an
//! `impl relations::RelationForm<M>` on the annotated unit struct.
//!
//! The shim has no logic of its own: it resolves the path from `CARGO_MANIFEST_DIR` (or,
//! when no such file exists there, from the directory of the invoking source file, as
//! `include_str!` does — which is what trybuild's generated projects need), hands
//! the text to [`relations_dsl::expand`], and turns diagnostics into one `compile_error!`
//! with a rendered `file:line:col` snippet, attached to the path literal. On error the struct
//! is still emitted, so one mistake in a `.rel` file gives one error.
//!
//! ```
//! use relations::{RelationForm, relation_form};
//!
//! // The path is relative to the invoking crate's manifest (here this crate's).
//! #[relation_form("../relations/forms/point_plane_gap.rel")]
//! pub struct Gap;
//!
//! assert_eq!(Gap::RANK, 1);
//! assert_eq!(Gap::NAME, "point_plane_gap");
//! ```

use proc_macro::TokenStream;
use quote::quote;
use syn::{ItemStruct, LitStr, parse_macro_input};

/// Expands the `.rel` file named by the attribute into a `RelationForm` impl.
#[proc_macro_attribute]
pub fn relation_form(attr: TokenStream, item: TokenStream) -> TokenStream {
    let path = parse_macro_input!(attr as LitStr);
    let item = parse_macro_input!(item as ItemStruct);
    expand(&path, &item).into()
}

fn expand(path: &LitStr, item: &ItemStruct) -> proc_macro2::TokenStream {
    let stub = quote! {
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
        #item
    };
    let relative = path.value();
    let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    let from_manifest = std::path::Path::new(&root).join(&relative);
    let from_caller = proc_macro::Span::call_site()
        .local_file()
        .and_then(|f| f.parent().map(|d| d.join(&relative)));
    let full = match from_caller {
        Some(candidate) if !from_manifest.exists() && candidate.exists() => candidate,
        _ => from_manifest,
    };
    let source = match std::fs::read_to_string(&full) {
        Ok(s) => s,
        Err(e) => {
            let msg = format!("cannot read relation form `{}`: {e}", full.display());
            let err = syn::Error::new(path.span(), msg).into_compile_error();
            return quote!(#stub #err);
        }
    };
    let include = full.display().to_string();
    match relations_dsl::expand(&item.ident, &source, &include) {
        Ok((docs, tokens)) => quote! {
            #(#[doc = #docs])*
            #stub
            #tokens
        },
        Err(diagnostics) => {
            let rendered = diagnostics.render(&relative, &source);
            // rustc prints its own `error:` before the message.
            let rendered = rendered.strip_prefix("error: ").unwrap_or(&rendered);
            let err = syn::Error::new(path.span(), rendered).into_compile_error();
            // The include keeps Cargo watching the file, so fixing it triggers a rebuild.
            quote! {
                #stub
                const _: &str = include_str!(#include);
                #err
            }
        }
    }
}
