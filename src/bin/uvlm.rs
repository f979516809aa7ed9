//! The `uvlm` command-line program (to be written).
fn main() {}
