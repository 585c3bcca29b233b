#!/usr/bin/env bash
# The documentation site: the MkDocs pages into site/, then the Rust crates' API
# (cargo doc) into site/rust/, linked from the page "Rust crates".
set -euo pipefail
cd "$(dirname "$0")/.."
NO_MKDOCS_2_WARNING=1 .venv/bin/mkdocs build --strict --quiet
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/tmp/dgp-doc-target}"
cargo doc --no-deps -p continuation -p dgp-core
rm -rf site/rust
cp -r "$CARGO_TARGET_DIR/doc" site/rust
echo "site/index.html, site/rust/continuation/index.html, site/rust/dgp_core/index.html"
