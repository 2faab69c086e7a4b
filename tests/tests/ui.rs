//! Each mistake in a `.rel` file is refused at compile time with one diagnostic that points
//! at the offending token.

#[test]
fn dsl_mistakes_fail_to_compile() {
    let t = trybuild::TestCases::new();
    t.compile_fail("ui/*.rs");
}
