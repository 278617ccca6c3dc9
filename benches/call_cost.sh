#!/usr/bin/env bash
# Instructions per set+doStep+get through each packaged FMU's C ABI, counted by callgrind:
#   benches/call_cost.sh [FMU_DIR]      (default target/fmu; run `cargo xtask package` first)
# Prints one line per FMU: instructions per iteration, inside fmi2SetReal + fmi2DoStep + fmi2GetReal
# (and for the plant also with two values each way: voltage and road height in, body
# displacement and acceleration out); for RoadProfile (no inputs) inside fmi2DoStep +
# fmi2GetReal, on its ISO 8608 road (the studies' class C at 20 m/s) and on the bump;
# then the floor: the same loop on a hand-written exact plant step in C (benches/c/call_cost.c).
set -euo pipefail
cd "$(dirname "$0")/.."
fmu_dir=$(realpath -m "${1:-target/fmu}") # relative to the project root, or absolute
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
headers=$(.venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')
gcc -std=c99 -O2 -I "$headers" benches/c/call_cost.c -o "$work/call_cost" -ldl -lm
count() { # functions... -- call_cost arguments -> collected instructions
    local toggles=()
    while [ "$1" != "--" ]; do toggles+=("--toggle-collect=$1"); shift; done
    shift
    valgrind --tool=callgrind --callgrind-out-file="$work/cg.out" "${toggles[@]}" \
        "$work/call_cost" "$@" >/dev/null 2>"$work/cg.log"
    grep -E '^summary:' "$work/cg.out" | awk '{print $2}'
}
fmi=(fmi2SetReal fmi2DoStep fmi2GetReal --)
for id in VcmQuarterCar PidController AdrcController; do
    dir="$work/$id"; mkdir -p "$dir"; unzip -q "$fmu_dir/$id.fmu" -d "$dir"
    guid=$(grep -o 'guid="[^"]*"' "$dir/modelDescription.xml" | head -1 | cut -d'"' -f2)
    scenario=controller; [ "$id" = VcmQuarterCar ] && scenario=plant
    a=$(count "${fmi[@]}" "$dir" "$id" "$guid" "$scenario" 1000)
    b=$(count "${fmi[@]}" "$dir" "$id" "$guid" "$scenario" 11000)
    echo "$id: $(( (b - a) / 10000 )) instructions per set+doStep+get"
    if [ "$id" = VcmQuarterCar ]; then # all the plant's inputs in one call, two outputs in another
        a=$(count "${fmi[@]}" "$dir" "$id" "$guid" plant2 1000)
        b=$(count "${fmi[@]}" "$dir" "$id" "$guid" plant2 11000)
        echo "$id with two values each way: $(( (b - a) / 10000 )) instructions per set+doStep+get"
    fi
done
dir="$work/RoadProfile"; mkdir -p "$dir"; unzip -q "$fmu_dir/RoadProfile.fmu" -d "$dir"
guid=$(grep -o 'guid="[^"]*"' "$dir/modelDescription.xml" | head -1 | cut -d'"' -f2)
for scenario in road bump; do
    a=$(count fmi2DoStep fmi2GetReal -- "$dir" RoadProfile "$guid" "$scenario" 1000)
    b=$(count fmi2DoStep fmi2GetReal -- "$dir" RoadProfile "$guid" "$scenario" 11000)
    what="ISO 8608 road, class C at 20 m/s"; [ "$scenario" = bump ] && what="half-sine bump"
    echo "RoadProfile, $what: $(( (b - a) / 10000 )) instructions per doStep+get"
done
floor=(floor_set_voltage floor_do_step floor_get_displacement --)
a=$(count "${floor[@]}" floor 1000)
b=$(count "${floor[@]}" floor 11000)
echo "floor (hand-written exact plant step in C, gcc -O2): $(( (b - a) / 10000 )) instructions per set+doStep+get"
