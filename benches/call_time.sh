#!/usr/bin/env bash
# Wall time per set+doStep+get through each packaged FMU's C ABI, against the floor:
#   benches/call_time.sh [--quick] [--repeats N] [--iterations N] [FMU_DIR]
#                                   (default target/fmu; run `cargo xtask package` first)
# The host is benches/c/call_cost.c (as for benches/call_cost.sh) without valgrind: per repeat
# it runs the floor (the hand-written exact plant step in C) and the three FMUs one after the
# other, each in its own process timing its loop alone (inputs computed beforehand, 1 ms steps,
# one value set and one read), and takes each FMU's time over the floor's of the same repeat.
# Prints the median (min..max) over the repeats per FMU and one `RESULT` line per figure, for
# the smoke test (tests/python/test_benchmarks.py runs it with --quick). Not part of the test run.
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=11 iterations=1000000 fmu_dir=target/fmu
while [ $# -gt 0 ]; do
    case "$1" in
        --quick) repeats=1 iterations=10000 ;;
        --repeats) repeats=$2; shift ;;
        --iterations) iterations=$2; shift ;;
        *) fmu_dir=$1 ;;
    esac
    shift
done
fmu_dir=$(realpath -m "$fmu_dir")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
headers=$(.venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')
gcc -std=c99 -O2 -I "$headers" benches/c/call_cost.c -o "$work/call_cost" -ldl -lm
fmus=(VcmQuarterCar PidController AdrcController)
declare -A guid scenario
for id in "${fmus[@]}"; do
    mkdir -p "$work/$id"; unzip -q "$fmu_dir/$id.fmu" -d "$work/$id"
    guid[$id]=$(grep -o 'guid="[^"]*"' "$work/$id/modelDescription.xml" | head -1 | cut -d'"' -f2)
    scenario[$id]=controller; [ "$id" = VcmQuarterCar ] && scenario[$id]=plant
done
ns() { "$work/call_cost" "$@" 2>&1 >/dev/null | sed -n 's/^ns_per_iteration //p'; }
for ((r = 0; r < repeats; r++)); do
    floor=$(ns floor "$iterations")
    echo "floor $floor $floor" >>"$work/times"
    for id in "${fmus[@]}"; do
        t=$(ns "$work/$id" "$id" "${guid[$id]}" "${scenario[$id]}" "$iterations")
        echo "$id $t $floor" >>"$work/times"
    done
done
echo "set+doStep+get, $iterations iterations per process, $repeats repeat(s): ns per iteration, and / floor of the same repeat; median (min..max)"
for id in floor "${fmus[@]}"; do
    awk -v id="$id" '
        $1 == id { n++; t[n] = $2; q[n] = $2 / $3 }
        function sort(a, m,   i, j, x) { for (i = 2; i <= m; i++) { x = a[i]; for (j = i - 1; j > 0 && a[j] > x; j--) a[j + 1] = a[j]; a[j + 1] = x } }
        function median(a, m) { return m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2 }
        END {
            sort(t, n); sort(q, n)
            printf "%-15s %8.2f ns (%.2f..%.2f)   / floor %6.2f (%.2f..%.2f)\n", id, median(t, n), t[1], t[n], median(q, n), q[1], q[n]
            printf "RESULT call_time %s %.4f %.4f %.4f %.4f %.4f %.4f\n", id, median(t, n), t[1], t[n], median(q, n), q[1], q[n] > "/dev/stderr"
        }' "$work/times"
done
