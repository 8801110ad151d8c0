#!/usr/bin/env bash
# Runs every test of the project: installs the Python package with its test
# extras (this builds the Rust extension once, in release mode), then the Rust
# tests (release mode: the simulator tests are too slow in debug) and the
# Python tests.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet ".[test]"
cargo test --release --workspace
python3 -m pytest -q python/tests
