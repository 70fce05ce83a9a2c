//! Every diagnostic `flat_robot!` can show a user is a checked-in snapshot (tests/ui/*.stderr).
//! Bless new or changed messages with
//! `TRYBUILD=overwrite cargo test -p flatarm-macros --test compile_fail`.

#[test]
fn bad_designs_fail_to_build_with_a_clear_message() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
