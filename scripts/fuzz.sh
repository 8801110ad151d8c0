#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ for a bounded time each.
#
#   scripts/fuzz.sh [SECONDS]     (default 60 per target)
#
# Seeds: the built-in URDF and the malformed-input corpus (tests/data/malformed/).
# The working corpus (fuzz/corpus/) and crash artifacts (fuzz/artifacts/) are
# not committed; a crash found is turned into a file of tests/data/malformed/
# with its manifest entry. Skips (exit 0) with a message when cargo-fuzz or a
# nightly toolchain is missing, so CI can call it unconditionally.
# Building the targets (rapier included, instrumented) is the slow part; see
# fuzz/README.md for the measured time.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "fuzz.sh: cargo-fuzz is not installed (cargo install cargo-fuzz --locked); skipping"
    exit 0
fi
if ! cargo +nightly --version >/dev/null 2>&1; then
    echo "fuzz.sh: no nightly toolchain (rustup toolchain install nightly); skipping"
    exit 0
fi

seeds_urdf="$(mktemp -d)"
trap 'rm -rf "$seeds_urdf"' EXIT
cp crates/sqd-sim/robots/sqd_humanoid.urdf tests/data/malformed/urdf/*.urdf "$seeds_urdf/"

cd fuzz
start=$(date +%s)
cargo +nightly fuzz build --release
echo "fuzz.sh: built the targets in $(( $(date +%s) - start )) s"

status=0
run() {
    local target="$1"; shift
    mkdir -p "corpus/$target"
    echo "fuzz.sh: $target for $seconds s"
    # -rss_limit_mb: a URDF is capped at 16 MiB, so 2 GB of RSS means a leak or blow-up.
    if ! cargo +nightly fuzz run --release "$target" "corpus/$target" "$@" -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1; then
        echo "fuzz.sh: $target FAILED: see fuzz/artifacts/$target/"
        status=1
    fi
}
run urdf "$seeds_urdf"
run mcap_log ../tests/data/malformed/log
run pattern_file ../tests/data/malformed/pattern
exit $status
