//! Compile tests of `ocp!` used as a user crate would: programs that must compile cleanly
//! (`pass/`), and mistakes that must be reported at the offending tokens with a clear message
//! (`ui/<category>/<case>.rs`, each beside its reviewed `.stderr`).

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.pass("pass/*.rs");
    t.compile_fail("ui/*/*.rs");
}
