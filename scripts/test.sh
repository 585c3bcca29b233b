#!/usr/bin/env bash
# The whole test suite: the formatters and linters, the Rust engine's tests, the Python
# package's (the documentation site's build and pages included), then its types
# (mypy --strict, configured in pyproject.toml).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --release --all-targets -p continuation -p dgp-core -p dgp-py -- -D warnings
.venv/bin/ruff check python tests
.venv/bin/ruff format --check python tests
cargo test --release -p continuation -p dgp-core
.venv/bin/python -m pytest tests/python -q
.venv/bin/python -m mypy
