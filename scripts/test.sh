#!/usr/bin/env bash
# The whole test suite: the Rust engine's tests, then the Python package's, then its types
# (mypy --strict, configured in pyproject.toml).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release -p continuation -p dgp-core
.venv/bin/python -m pytest tests/python -q
.venv/bin/python -m mypy
