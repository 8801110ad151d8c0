#!/usr/bin/env bash
# Runs every test of the project: installs the Python package with its test
# extras (this builds the Rust extension once, in release mode), then the Rust
# tests (release mode: the simulator tests are too slow in debug) and the
# Python tests. The vendored rapier3d (vendor/README.md) is not a workspace
# member: its tests (its unit tests, among them the patch's, and its multibody
# tests) run from its own manifest.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet ".[test]"
cargo test --release --workspace
cargo test --release --manifest-path vendor/rapier3d/Cargo.toml \
    --target-dir target/rapier3d-patch --lib --tests
python3 -m pytest -q python/tests
