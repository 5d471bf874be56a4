//! Compile tests of `ocp!` used as a user crate would: mistakes that must be reported at the
//! offending tokens with a clear message (`ui/<category>/<case>.rs`, each beside its reviewed
//! `.stderr`). The programs that must compile cleanly (`pass/`) are test targets of their own
//! (Cargo.toml), run with the rest of the tests.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("ui/*/*.rs");
}
