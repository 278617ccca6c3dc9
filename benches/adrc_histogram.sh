#!/usr/bin/env bash
# Instructions per ADRC sample on the paper's scenarios, counted by callgrind (repeatable):
#   benches/adrc_histogram.sh [--libm]
# Runs benches/adrc_sample_histogram.rs under callgrind once per scenario (step 1 s, bump 1 s,
# cam 3.6 s, ISO road 5 s at 1 ms), one dump per call of its never-inlined `adrc_sample`, and
# prints min / median / p99 / max per scenario, the powf (fal) part, and a histogram. With
# --libm the crate is built without std, its float functions from libm (the no_std path).
set -euo pipefail
cd "$(dirname "$0")/.."
features=() dir=target/callgrind
[ "${1:-}" = --libm ] && features=(--no-default-features --features alloc) dir=target/callgrind-libm
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The release (and so bench) profile strips symbols; callgrind needs the function names. A
# separate target directory (one per feature set) keeps the unstripped build from replacing the
# normal one. -p: with the whole workspace selected, the FMU crates would turn std back on.
bin=$(CARGO_PROFILE_BENCH_STRIP=none CARGO_TARGET_DIR=$dir \
    cargo bench -p vcm_adrc --bench adrc_sample_histogram "${features[@]}" --no-run 2>&1 |
    sed -n 's/.*Executable .*(\(.*\))$/\1/p' | tail -1)
[ -x "$bin" ] || { echo "adrc_histogram.sh: bench binary not found" >&2; exit 1; }
wrapper='adrc_sample_histogram::adrc_sample'
args=()
for scenario in step bump cam iso; do
    valgrind --tool=callgrind --callgrind-out-file="$work/$scenario.out" --combine-dumps=yes \
        --toggle-collect="$wrapper" --dump-after="$wrapper" "$bin" "$scenario" >/dev/null 2>"$work/$scenario.log"
    args+=("$scenario=$work/$scenario.out")
done
python3 benches/adrc_histogram.py "${args[@]}"
