//! Snapshots of every form's generated code (expanded, parsed as a `syn::File`, pretty
//! printed) and of its symbolic Jacobian listing. A change to the compiler that alters
//! generated code shows up here as a reviewable diff.

use quote::format_ident;

fn camel(name: &str) -> String {
    name.split('_')
        .map(|w| w[..1].to_uppercase() + &w[1..])
        .collect()
}

#[test]
fn generated_code_of_every_form() {
    for (name, source) in taskmap_tests::form_sources() {
        let compiled = relations_dsl::compile(&source).expect("registered forms compile");
        let ident = format_ident!("{}", camel(&name));
        // A fixed include path keeps the snapshot independent of where the repository lives.
        let tokens = relations_dsl::emit::emit(&compiled, &ident, &format!("forms/{name}.rel"));
        let file: syn::File = syn::parse2(quote::quote! {
            pub struct #ident;
            #tokens
        })
        .expect("generated code is valid Rust");
        insta::assert_snapshot!(format!("{name}_code"), prettyplease::unparse(&file));
    }
}

#[test]
fn symbolic_jacobian_listing_of_every_form() {
    for (name, source) in taskmap_tests::form_sources() {
        let compiled = relations_dsl::compile(&source).expect("registered forms compile");
        insta::assert_snapshot!(format!("{name}_jacobian"), compiled.listing);
    }
}
