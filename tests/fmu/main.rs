//! The packaged FMU driven through its C API like a master: the normal sequence,
//! misuse, random call sequences, hardening, instances in threads, the `fmi`
//! crate's importer as a second master, and the same binary through its FMI 3.0
//! functions.

mod support;

mod api;
mod fmi3;
mod hardening;
mod random_calls;
mod resolution;
mod rust_fmi;
mod threads;
