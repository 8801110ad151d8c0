#!/usr/bin/env bash
# sqd-core must build without std and without alloc. No extra rustup targets can
# be installed here, so this checks on the host:
#  1. `#![no_std]` present, and no `extern crate std/alloc` outside the
#     `#[cfg(test)]` module at the end of a file (unit tests may use std);
#  2. the dependency graph of sqd-core enables no `std`/`alloc` feature;
#  3. scripts/no-alloc-check: a `#![no_std]`, `#![no_main]` static binary with
#     no global allocator and no libc links against it, and running it solves a
#     small DDP problem (exit code 0). It resolves offline from the registry
#     cache the workspace build filled (same nalgebra/libm versions).
set -euo pipefail
cd "$(dirname "$0")/.."
grep -q '^#!\[no_std\]' crates/sqd-core/src/lib.rs || { echo "sqd-core lost #![no_std]"; exit 1; }
for f in crates/sqd-core/src/*.rs; do
    # Lines before the file's first `#[cfg(test)]` are library code.
    if awk '/^#\[cfg\(test\)\]/ { exit } /extern crate (std|alloc)/ { print FILENAME ":" FNR ": " $0; found = 1 } END { exit !found }' "$f"; then
        echo "sqd-core library code uses std/alloc"; exit 1
    fi
done
features=$(cargo tree -p sqd-core -e features --prefix none --edges normal 2>/dev/null | grep -E 'feature "(std|alloc)"' || true)
if [ -n "$features" ]; then echo "sqd-core dependencies enable std/alloc:"; echo "$features"; exit 1; fi
CARGO_TARGET_DIR="$PWD/target/no-alloc-check" cargo build --quiet --release --offline \
    --manifest-path scripts/no-alloc-check/Cargo.toml
target/no-alloc-check/release/sqd-no-alloc-check || { echo "no-alloc-check binary failed (exit $?)"; exit 1; }
echo "sqd-core: no_std, no alloc (links and runs without an allocator)"
