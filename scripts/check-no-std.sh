#!/usr/bin/env bash
# sqd-core must build without std and without alloc. No extra rustup targets can
# be installed here, so this checks on the host:
#  1. no `extern crate std/alloc` in the sources, and `#![no_std]` present;
#  2. the dependency graph of sqd-core enables no `std`/`alloc` feature;
#  3. scripts/no-alloc-check: a `#![no_std]`, `#![no_main]` static binary with
#     no global allocator and no libc links against it, and running it solves a
#     small DDP problem (exit code 0). It resolves offline from the registry
#     cache the workspace build filled (same nalgebra/libm versions).
set -euo pipefail
cd "$(dirname "$0")/.."
grep -q '^#!\[no_std\]' crates/sqd-core/src/lib.rs || { echo "sqd-core lost #![no_std]"; exit 1; }
if grep -rnE 'extern crate (std|alloc)' crates/sqd-core/src; then echo "sqd-core uses std/alloc"; exit 1; fi
features=$(cargo tree -p sqd-core -e features --prefix none --edges normal 2>/dev/null | grep -E 'feature "(std|alloc)"' || true)
if [ -n "$features" ]; then echo "sqd-core dependencies enable std/alloc:"; echo "$features"; exit 1; fi
CARGO_TARGET_DIR="$PWD/target/no-alloc-check" cargo build --quiet --release --offline \
    --manifest-path scripts/no-alloc-check/Cargo.toml
target/no-alloc-check/release/sqd-no-alloc-check || { echo "no-alloc-check binary failed (exit $?)"; exit 1; }
echo "sqd-core: no_std, no alloc (links and runs without an allocator)"
