//! The `flatarm` command line (being written).
fn main() {}
