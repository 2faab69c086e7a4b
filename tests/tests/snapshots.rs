//! Snapshots of every form's generated code (expanded, parsed as a `syn::File`, pretty
//! printed) and of its symbolic Jacobian listing, one per `.rel` file, discovered. A change
//! to the compiler that alters generated code shows up here as a reviewable diff. A derived
//! form's code calls its base's; its Jacobians are its base's, so it has no listing of its own.

use quote::format_ident;
use relations_dsl::library::type_name;

#[test]
fn generated_code_of_every_form() {
    let library = taskmap_tests::library();
    for entry in &library.entries {
        let compiled = entry.result.as_ref().expect("registered forms compile");
        let ident = format_ident!("{}", type_name(&entry.name));
        let base = compiled
            .ir
            .base
            .as_deref()
            .map(|b| format_ident!("{}", type_name(b)));
        // A fixed include path keeps the snapshot independent of where the repository lives.
        let include = format!("forms/{}.rel", entry.name);
        let tokens = relations_dsl::emit::emit(compiled, &ident, &include, base.as_ref());
        let file: syn::File = syn::parse2(quote::quote! {
            pub struct #ident;
            #tokens
        })
        .expect("generated code is valid Rust");
        insta::assert_snapshot!(format!("{}_code", entry.name), prettyplease::unparse(&file));
    }
}

#[test]
fn symbolic_jacobian_listing_of_every_form() {
    let library = taskmap_tests::library();
    for entry in &library.entries {
        let compiled = entry.result.as_ref().expect("registered forms compile");
        if compiled.ir.base.is_none() {
            insta::assert_snapshot!(format!("{}_jacobian", entry.name), compiled.listing);
        }
    }
}
