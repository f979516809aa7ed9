# Two commands for users: `make demo` and `make test` (see README.md).
.PHONY: test demo
test:
	cargo test --workspace --release
demo:
	@echo "make demo: not yet built"; exit 1
