#!/usr/bin/env bash
# Miri (undefined-behaviour checker) over the pure Rust parts where it is practical
# (issue 6, "Memory safety"): the airfoil and aircraft parsers' unit tests and the
# in-process C API tour of tests/robust_miri.rs (raw pointers, C strings, boxed
# instance and state handles of src/fmi/exports.rs) on a four-panel aircraft.
# Needs the nightly toolchain with the miri and rust-src components
# (`rustup component add miri rust-src --toolchain nightly`). File access needs
# -Zmiri-disable-isolation. The solver on a real aircraft is out of reach: Miri runs
# some 10^3-10^4 times slower than native code.
set -euo pipefail
cd "$(dirname "$0")/.."
export MIRIFLAGS="${MIRIFLAGS:--Zmiri-disable-isolation}"
cargo +nightly miri test --lib geometry
cargo +nightly miri test --test robust_miri
