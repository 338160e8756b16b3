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

lint: ## formatting, clippy, ruff, mypy and the import layers
	cargo fmt --check
	cargo clippy --all-targets -- -D warnings
	ruff check python tests scripts benches
	mypy
	lint-imports --no-cache
	lint-imports --no-cache --config .ci/layers-minimal.toml

demo: ## run the demo into landnav-demo/
	landnav demo

figures: ## regenerate every figure (docs/figures.md) and check the README and docs/ against them
	python3 scripts/readme_figures.py --check

docs: ## the configuration reference from the schema, and the documentation site in site/
	python3 scripts/config_reference.py
	mkdocs build --strict
