#!/usr/bin/env bash
# Installs dgpsolver for development: a virtual environment in .venv with the Rust core
# built in release mode by maturin. Needs a Rust toolchain (cargo) and Python >= 3.9.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo >/dev/null || { echo "install.sh: cargo not found; install a Rust toolchain (rustup)" >&2; exit 1; }
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "maturin>=1.5,<2" numpy pytest
.venv/bin/maturin develop --release --quiet --extras test,dask
