#!/usr/bin/env bash
# Bounded-time fuzzing for CI, on the stable toolchain and without cargo-fuzz.
#
#   scripts/ci-fuzz.sh [SECONDS]     (default 60 per target)
#
# Builds the libFuzzer targets of fuzz/ with the coverage instrumentation
# cargo-fuzz uses for `--sanitizer none` (those flags are all stable rustc
# flags; only the sanitizers need nightly), then runs each target for SECONDS,
# seeded with the built-in URDF and the malformed-input corpus. Fails if a
# target finds a crash, an abort, a hang (-timeout) or an out-of-memory
# (-rss_limit_mb); the input is left in fuzz/artifacts/TARGET/.
#
# Cheaper than `cargo fuzz build --release` (measured 12.5 min CPU) because:
# cargo-fuzz forces -Ccodegen-units=1 in release; here the fuzz profile
# (fuzz/Cargo.toml `[profile.ci-fuzz]`) keeps the default codegen units,
# builds the dependencies at opt-level 1 and only our crates at opt-level 3.
# No AddressSanitizer: safe Rust needs it little, and the out-of-memory and
# timeout limits of libFuzzer still apply. scripts/fuzz.sh (nightly, ASan)
# remains the long local run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"

export RUSTFLAGS="-Cpasses=sancov-module \
 -Cllvm-args=-sanitizer-coverage-level=4 \
 -Cllvm-args=-sanitizer-coverage-inline-8bit-counters \
 -Cllvm-args=-sanitizer-coverage-pc-table \
 -Cllvm-args=-sanitizer-coverage-trace-compares \
 -Cllvm-args=-sanitizer-coverage-stack-depth \
 -Cllvm-args=-simplifycfg-branch-fold-threshold=0 \
 --cfg fuzzing -Cdebug-assertions"
target_dir="${CARGO_TARGET_DIR:-fuzz/target}"
bin="$target_dir/x86_64-unknown-linux-gnu/ci-fuzz"

start=$(date +%s)
cargo build --manifest-path fuzz/Cargo.toml --profile ci-fuzz \
    --target x86_64-unknown-linux-gnu --target-dir "$target_dir" --bins
echo "ci-fuzz.sh: built the targets in $(( $(date +%s) - start )) s"

shopt -s nullglob  # tests/data/fuzz_findings/ may hold no finding
seeds="$(mktemp -d)"
trap 'rm -rf "$seeds"' EXIT
status=0
run() {
    local target="$1"; shift
    local corpus="$seeds/$target"
    mkdir -p "$corpus" "fuzz/artifacts/$target"
    [ $# -eq 0 ] || cp "$@" "$corpus/"
    echo "ci-fuzz.sh: $target for $seconds s ($(ls "$corpus" | wc -l) seeds)"
    # -rss_limit_mb: every input is small (URDFs are capped at 16 MiB), so
    # 2 GB of RSS means a blow-up; -timeout: a single input taking 10 s hangs.
    if ! "$bin/$target" "$corpus" -max_total_time="$seconds" -rss_limit_mb=2048 \
        -timeout=10 -print_final_stats=1 -artifact_prefix="fuzz/artifacts/$target/" \
        2>"$seeds/$target.log"; then
        tail -n 40 "$seeds/$target.log"
        echo "ci-fuzz.sh: $target FAILED: the input is in fuzz/artifacts/$target/"
        status=1
    else
        grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+.*DONE" "$seeds/$target.log" || true
    fi
}
run urdf crates/sqd-sim/robots/sqd_humanoid.urdf tests/data/malformed/urdf/*.urdf
run mcap_log tests/data/malformed/log/*.mcap tests/data/fuzz_findings/*.mcap
run pattern_file tests/data/malformed/pattern/*.sqdpat
echo "ci-fuzz.sh: done in $(( $(date +%s) - start )) s"
exit $status
