#!/usr/bin/env bash
# Installs dgpsolver for development: a virtual environment in .venv with the Rust core
# built in release mode by maturin. Needs a Rust toolchain (cargo) and Python >= 3.9.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo >/dev/null || { echo "install.sh: cargo not found; install a Rust toolchain (rustup)" >&2; exit 1; }
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "maturin>=1.5,<2" numpy pytest
.venv/bin/maturin develop --release --quiet --extras test,dask,docs
# Debian packages of the tests, installed when missing (as root with apt): Chromium renders
# the HTML views in the browser tests (tests/python/test_pictures.py), PHCpack's blackbox
# solver is the independent solve of tests/python/test_phcpack.py, Singular's exact
# Groebner bases count the special robots' solutions in tests/python/test_special_robots.py.
missing=()
command -v chromium >/dev/null || missing+=(chromium)
command -v phc >/dev/null || missing+=(phcpack)
command -v Singular >/dev/null || missing+=(singular)
if [ ${#missing[@]} -gt 0 ] && command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"; } >/dev/null 2>&1 \
        || echo "install.sh: could not install ${missing[*]} (the tests need them)" >&2
fi
