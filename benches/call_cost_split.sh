#!/usr/bin/env bash
# Where the instructions of one set+doStep+get go, FMI layer against model, by callgrind:
#   benches/call_cost_split.sh [--build-only]
# (--build-only: only the unstripped builds below, and adrc_histogram.sh's, then exit; `cargo
# xtask test` runs it beside the first tests, so that the benchmark tests find them built.)
# Builds the three FMU cdylibs for the host with symbols (the release profile strips them; a
# separate target directory keeps the normal build) and the bench benches/model_cost.rs, then
# counts per iteration, each as the difference of a 1 000- and an 11 000-iteration run:
#   total = inside fmi2SetReal + fmi2DoStep + fmi2GetReal of the FMU, driven by
#           benches/c/call_cost.c exactly as benches/call_cost.sh does;
#   model = the same loop run natively on the library (model_cost.rs: set the input, the exact
#           1 ms plant step or the sampled controller's 1 ms advance, read the output; for
#           RoadProfile on its ISO 8608 road, the RoadCursor's height at the next 1 ms), inside
#           its never-inlined iteration function: the model's step and outputs and nothing else;
#   layer = total - model: the FMI layer (NULL and panic guard, calling sequence, value
#           references, settable and finite checks, time arguments, the slave's adapter code).
# Then prints the functions of the FMU with the most instructions per iteration (exclusive).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=target/callgrind # shared with benches/adrc_histogram.sh: the same unstripped build settings
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export CARGO_PROFILE_RELEASE_STRIP=none CARGO_PROFILE_BENCH_STRIP=none CARGO_TARGET_DIR=$dir
cargo build --quiet --release -p vcm_quarter_car -p pid_controller -p adrc_controller -p road_profile
model_bin=$(cargo bench -p vcm_adrc --bench model_cost --no-run 2>&1 | sed -n 's/.*Executable .*(\(.*\))$/\1/p' | tail -1)
[ -x "$model_bin" ] || { echo "call_cost_split.sh: model_cost bench binary not found" >&2; exit 1; }
if [ "${1:-}" = --build-only ]; then
    cargo bench --quiet -p vcm_adrc --bench adrc_sample_histogram --no-run
    exit 0
fi
model_count() { # loop n -> instructions inside its iteration function
    valgrind --tool=callgrind --callgrind-out-file="$work/model.out" --toggle-collect="model_cost::$1_iteration" \
        "$model_bin" "$1" "$2" >/dev/null 2>"$work/log"
    grep -E '^summary:' "$work/model.out" | awk '{print $2}'
}
headers=$(.venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')
gcc -std=c99 -O2 -I "$headers" benches/c/call_cost.c -o "$work/call_cost" -ldl -lm
run() { # id crate scenario n -> callgrind output file
    local out="$work/$1.$4.out"
    valgrind --tool=callgrind --callgrind-out-file="$out" \
        --toggle-collect=fmi2SetReal --toggle-collect=fmi2DoStep --toggle-collect=fmi2GetReal \
        "$work/call_cost" "$work/$1" "$1" "$guid" "$3" "$4" >/dev/null 2>"$work/log"
    echo "$out"
}
for spec in VcmQuarterCar:vcm_quarter_car:plant:plant PidController:pid_controller:controller:pid \
    AdrcController:adrc_controller:controller:adrc RoadProfile:road_profile:road:road; do
    IFS=: read -r id crate scenario loop <<<"$spec"
    mkdir -p "$work/$id/binaries/linux64"
    cp "$dir/release/lib$crate.so" "$work/$id/binaries/linux64/$id.so"
    guid=$(grep -o 'guid="[^"]*"' "modelDescription/$id.xml" | head -1 | cut -d'"' -f2)
    # Two runs, 1 000 and 11 000 iterations: their difference is 10 000 iterations without start-up.
    short=$(run "$id" "$crate" "$scenario" 1000)
    long=$(run "$id" "$crate" "$scenario" 11000)
    model=$(( ($(model_count "$loop" 11000) - $(model_count "$loop" 1000)) / 10000 ))
    python3 - "$short" "$long" "$id" "$model" <<'EOF'
import re, subprocess, sys
short, long, model_id, model = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])

def functions(path):
    """{function: exclusive instructions} from callgrind_annotate (run from /: it shortens the
    paths of files below its working directory, and the names must match between the runs)."""
    text = subprocess.run(["callgrind_annotate", "--auto=no", "--inclusive=no", "--threshold=100", path],
                          capture_output=True, text=True, check=True, cwd="/").stdout
    out = {}
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+)\s+(?:\([^)]*\)\s+)?(\S.*)$", line)
        if m and "PROGRAM TOTALS" not in line:
            out[m.group(2)] = out.get(m.group(2), 0) + int(m.group(1).replace(",", ""))
    return out

def total(path):
    return int(re.search(r"^summary:\s*(\d+)", open(path).read(), re.M).group(1))

n = 10_000
all_ = round((total(long) - total(short)) / n)
calls = "doStep+get" if model_id == "RoadProfile" else "set+doStep+get"  # the road has no inputs
print(f"{model_id}: {all_} instructions per {calls}: model {model}, layer {all_ - model}")
fs_short, fs_long = functions(short), functions(long)
per = {k: (v - fs_short.get(k, 0)) / n for k, v in fs_long.items()}
for name, v in sorted(per.items(), key=lambda kv: -kv[1])[:6]:
    if v >= 1:
        short_name = re.sub(r" \[.*\]$", "", name)
        print(f"    {v:6.1f}  {short_name[:140]}")
EOF
done
