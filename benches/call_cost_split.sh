#!/usr/bin/env bash
# Where the instructions of one set+doStep+get go, FMI layer against model, by callgrind:
#   benches/call_cost_split.sh
# Builds the three FMU cdylibs for the host with symbols and line tables (the release profile
# strips them; a separate target directory keeps the normal build), runs benches/c/call_cost.c
# on each as benches/call_cost.sh does, and splits the per-iteration count:
#   model = the slave's own step, `<Model as Slave>::do_step` with everything it calls (for the
#           plant the library's exact step, inlined into it; for a controller its sampler and
#           its algorithm), plus the variable accessors the slave declares (the closures of its
#           table, read and written by fmi2GetReal/fmi2SetReal);
#   layer = everything else inside fmi2SetReal + fmi2DoStep + fmi2GetReal (NULL and panic guard,
#           calling sequence, value references, settable and finite checks, time arguments).
# Then prints the functions with the most exclusive instructions per iteration.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=target/callgrind # shared with benches/adrc_histogram.sh: the same unstripped build settings
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
CARGO_PROFILE_RELEASE_STRIP=none CARGO_PROFILE_BENCH_STRIP=none CARGO_TARGET_DIR=$dir \
    cargo build --quiet --release -p vcm_quarter_car -p pid_controller -p adrc_controller
headers=$(.venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')
gcc -std=c99 -O2 -I "$headers" benches/c/call_cost.c -o "$work/call_cost" -ldl -lm
run() { # id crate scenario n -> callgrind output file
    local out="$work/$1.$4.out"
    valgrind --tool=callgrind --callgrind-out-file="$out" \
        --toggle-collect=fmi2SetReal --toggle-collect=fmi2DoStep --toggle-collect=fmi2GetReal \
        "$work/call_cost" "$work/$1" "$1" "$guid" "$3" "$4" >/dev/null 2>"$work/log"
    echo "$out"
}
for spec in VcmQuarterCar:vcm_quarter_car:plant PidController:pid_controller:controller AdrcController:adrc_controller:controller; do
    IFS=: read -r id crate scenario <<<"$spec"
    mkdir -p "$work/$id/binaries/linux64"
    cp "$dir/release/lib$crate.so" "$work/$id/binaries/linux64/$id.so"
    guid=$(grep -o 'guid="[^"]*"' "modelDescription/$id.xml" | head -1 | cut -d'"' -f2)
    # Two runs, 1 000 and 11 000 iterations: their difference is 10 000 iterations without start-up.
    short=$(run "$id" "$crate" "$scenario" 1000)
    long=$(run "$id" "$crate" "$scenario" 11000)
    python3 - "$short" "$long" "$id" "$crate" <<'EOF'
import re, subprocess, sys
short, long, model_id, crate = sys.argv[1:]

def functions(path, inclusive):
    """{function: instructions} from callgrind_annotate, one line per function (run from /: it
    shortens the paths of files below its working directory, and the names must not change)."""
    text = subprocess.run(["callgrind_annotate", "--auto=no", f"--inclusive={inclusive}", "--threshold=100", path],
                          capture_output=True, text=True, check=True, cwd="/").stdout
    out = {}
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+)\s+(?:\([^)]*\)\s+)?(\S.*)$", line)
        if m and not line.lstrip().startswith("=>") and "PROGRAM TOTALS" not in line:
            out[m.group(2)] = out.get(m.group(2), 0) + int(m.group(1).replace(",", ""))
    return out

def total(path):
    text = open(path).read()
    return int(re.search(r"^summary:\s*(\d+)", text, re.M).group(1))

def model(fs):
    step = sum(v for k, v in fs.items() if re.search(r"as fmi2_slave::slave::Slave>::do_step \[", k))
    # The table's closures are `FnOnce::call_once` symbols of the FMU's binary (the entries
    # with the binary's name; those without are code inlined into them).
    accessors = sum(v for k, v in fs.items() if "FnOnce::call_once [" in k and f"/{model_id}.so]" in k)
    return step + accessors

n = 10_000
inc_short, inc_long = functions(short, "yes"), functions(long, "yes")
all_ = (total(long) - total(short)) / n
mod = (model(inc_long) - model(inc_short)) / n
step = (sum(v for k, v in inc_long.items() if re.search(r"Slave>::do_step \[", k))
        - sum(v for k, v in inc_short.items() if re.search(r"Slave>::do_step \[", k))) / n
print(f"{model_id}: {all_:.0f} instructions per set+doStep+get: model {mod:.0f} (its step {step:.0f}, "
      f"its accessors {mod - step:.0f}), layer {all_ - mod:.0f}")
exc_short, exc_long = functions(short, "no"), functions(long, "no")
per = {k: (v - exc_short.get(k, 0)) / n for k, v in exc_long.items()}
for name, v in sorted(per.items(), key=lambda kv: -kv[1])[:8]:
    if v >= 1:
        print(f"    {v:6.1f}  {name[:150]}")
EOF
done
