# The README's two commands: `make demo` and `make test`.
# Every install step happens here, without root (the Python venvs of the tests and of
# the build tools, from PyPI), so a fresh machine needs nothing else.

AIRCRAFT ?= aircraft/transport.toml
FMU      ?= target/fmu/transport.fmu
VENV     := .venv
PY       := $(VENV)/bin/python
CARGO    ?= cargo
# The library's optional parts: the FMI adapter (the FMU) and the command line.
FEATURES := --features fmi,cli

.PHONY: test demo fmu tools libclang venv rust-test py-test bench bench-peer bench-fmu clean fuzz soak valgrind miri

## Build tools from PyPI in their own venv, no root: zig and cargo-zigbuild link the
## shipped library against glibc 2.17 (see fmu-build's LIBRARY_TARGET).
TOOLS    := .venv-tools
TOOLS_PY := $(TOOLS)/bin/python
tools: $(TOOLS)/.installed
$(TOOLS)/.installed: tools/build-requirements.txt
	python3 -m venv $(TOOLS)
	$(TOOLS_PY) -m pip install -q --upgrade pip
	$(TOOLS_PY) -m pip install -q -r tools/build-requirements.txt
	touch $@

## libclang for crates that run bindgen (through clang-sys), from PyPI's `libclang`
## wheel rather than a Debian package, so no root. The wheel has no compiler headers
## (stddef.h, which the FMI headers include): clang's own come with zig. Installed,
## and passed to cargo as LIBCLANG_PATH and BINDGEN_EXTRA_CLANG_ARGS, only while
## Cargo.lock has clang-sys: nothing is installed for nothing.
LIBCLANG_WHEEL := libclang==18.1.1
# found by the shell when used: make's own directory cache may predate the venv
SITE            = $(shell cd $(TOOLS)/lib/python3*/site-packages 2>/dev/null && pwd)
LIBCLANG_PATH   = $(SITE)/clang/native
NEEDS_LIBCLANG := $(shell grep -qs '^name = "clang-sys"' Cargo.lock && echo libclang)
CARGO_ENV       = $(if $(NEEDS_LIBCLANG),LIBCLANG_PATH="$(LIBCLANG_PATH)" \
                  BINDGEN_EXTRA_CLANG_ARGS="-isystem $(SITE)/ziglang/lib/include")
libclang: $(TOOLS)/.libclang
$(TOOLS)/.libclang: $(TOOLS)/.installed
	$(TOOLS_PY) -m pip install -q $(LIBCLANG_WHEEL)
	@test -f "$(LIBCLANG_PATH)/libclang.so" || { echo "$(LIBCLANG_WHEEL) has no libclang.so"; exit 1; }
	touch $@

## Python venv with fmpy, libcosimpy, fmu-manipulation-toolbox from PyPI.
venv: $(VENV)/.installed
$(VENV)/.installed: tests/python/requirements.txt
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r tests/python/requirements.txt
	touch $@

## The FMU of the default aircraft (and the uvlm command line): fmu-build builds the
## library for glibc 2.17 with the tools above, ships it stripped and writes its
## debug information beside the FMU (target/fmu/<name>.debug).
fmu: tools
	$(CARGO) build --release --workspace --bins $(FEATURES)
	PATH="$(abspath $(TOOLS))/bin:$$PATH" target/release/fmu-build --aircraft $(AIRCRAFT) --output $(FMU)

rust-test: $(NEEDS_LIBCLANG)
	$(CARGO_ENV) $(CARGO) test --workspace --release $(FEATURES)

py-test: fmu venv
	$(PY) -m pytest -q tests/python

test: rust-test py-test

demo: fmu venv
	$(PY) examples/demo.py $(FMU)

clean:
	$(CARGO) clean
	rm -rf $(VENV) $(TOOLS) out

## Benchmarks (figures, not tests): the benchmark cases with per-step times and the
## cost breakdown, against the direct-sum baseline of the same run.
bench:
	$(CARGO) run --release -q $(FEATURES) --bin bench

## The same case 1 in PteraSoftware 5.1.0 (own venv .venv-bench), ratio printed.
bench-peer:
	sh benches/bench-peer.sh

## The FMU's doStep through fmpy at 0.01 s steps with its defaults (100 wake rows),
## free and rigid wake: mean, median and 99th percentile.
bench-fmu: fmu venv
	$(PY) benches/fmu_dostep.py $(FMU)

## Robustness tools, outside `make test` for time: coverage-guided fuzzing
## (a crash lands in fuzz/regressions/, replayed by `make test`), the 100 000-step
## soak, valgrind memcheck of the Python FMU tests, and miri on the C API.
FUZZ_SECS ?= 60
fuzz:
	tools/fuzz.sh $(FUZZ_SECS)
soak:
	UVLM_SOAK_STEPS=100000 $(CARGO) test --release $(FEATURES) --test soak -- --nocapture
valgrind: fmu venv
	tools/valgrind-fmu.sh $(PY)
miri:
	tools/miri.sh
