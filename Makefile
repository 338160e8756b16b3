.DEFAULT_GOAL := help

help: ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN{FS=":.*## "}{printf "  %-12s %s\n", $$1, $$2}'

install: ## build the Rust core and install landnav with its test extras (editable)
	pip install maturin wheel && pip install --no-build-isolation -e ".[test]"

test: ## all tests: Rust core, then Python
	cargo test --locked --release -p landnav-core
	python3 -m pytest -q

bench: ## speed benchmarks (Python API and Rust core)
	python3 -m pytest benches --benchmark-only
	cargo run --release -p landnav-core --example throughput

lint: ## formatting and clippy
	cargo fmt --check
	cargo clippy --all-targets -- -D warnings

demo: ## run the demo into landnav-demo/
	landnav demo
