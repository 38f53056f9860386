//! Compile-time diagnostics of the adaptive design (`unknown`, `adaptation`): one trybuild case
//! per rule under `tests/ui/adaptive/`, each with its committed `.stderr`. Regenerate with
//! `TRYBUILD=overwrite cargo test --test adaptive_ui` and review the diff.

#[test]
fn adaptive_ui() {
    trybuild::TestCases::new().compile_fail("tests/ui/adaptive/*.rs");
}
