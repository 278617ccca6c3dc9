#!/usr/bin/env bash
# Binary sizes per release-profile knob, and each FMU's start-up time and heap per instance:
#   benches/size_startup.sh [--quick] [--repeats N] [FMU_DIR]   (default target/fmu under the
#                                                  project; `cargo xtask package` first)
# Needs gcc, valgrind, unzip and .venv (fmpy's C headers). Not part of the test run; the smoke
# test tests/python/test_benchmarks.py runs it once with --quick.
#
# 1. Sizes: the packaged .fmu files and the linux64 binary inside each. Then (not with --quick)
#    the four FMU cdylibs built for linux64 with `cargo build --release` under each variant of
#    the release profile, set with CARGO_PROFILE_RELEASE_* variables, each from scratch in its
#    own target directory (target/size-variants/<variant>; the cdylib-only rows with
#    `cargo rustc --crate-type cdylib` per crate, see below): the .so sizes and the wall time of
#    that cold build (dependencies included; one build each, so the times are single samples on
#    a noisy machine, not medians).
# 2. Start-up (benches/c/startup.c): per FMU, the time from fmi2Instantiate until the first
#    fmi2DoStep (1 ms) returns, for the first instance in the process and as the median
#    (min..max) over the following instances (--repeats, default 101), split into instantiate,
#    setup + initialisation and the first step.
# 3. Heap per instance: valgrind memcheck's heap summary of startup.c `heap` with 1 and with
#    1 + K instances (K = 10, 2 with --quick), each up to its first doStep and not freed;
#    (difference) / K is what one instance holds ("in use at exit") and how much it allocated
#    in total on the way ("total heap usage").
# Every figure is also printed as one `RESULT ...` line, for the smoke test.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
quick=0 repeats=101 fmu_dir=$root/target/fmu
while [ $# -gt 0 ]; do
    case $1 in
        --quick) quick=1; repeats=5 ;;
        --repeats) repeats=$2; shift ;;
        *) fmu_dir=$1 ;;
    esac
    shift
done
fmu_dir=$(realpath "$fmu_dir") # a relative FMU_DIR is the caller's
cd "$root"
extra=10; [ $quick = 1 ] && extra=2
fmus="VcmQuarterCar AdrcController PidController RoadProfile"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
headers=$(.venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')
gcc -std=c99 -O2 -I "$headers" benches/c/startup.c -o "$work/startup" -ldl

echo "## Sizes of the packaged FMUs ($fmu_dir)"
echo
echo "| FMU | .fmu [bytes] | binaries/linux64 .so [bytes] | platforms |"
echo "|---|---|---|---|"
for id in $fmus; do
    fmu=$fmu_dir/$id.fmu
    so=$(unzip -l "$fmu" "binaries/linux64/$id.so" | awk 'NR == 4 {print $1}')
    platforms=$(unzip -Z1 "$fmu" 'binaries/*' | cut -d/ -f2 | sort -u | tr '\n' ' ')
    echo "| $id | $(stat -c %s "$fmu") | $so | $platforms|"
    echo "RESULT fmu_size $id $(stat -c %s "$fmu") $so" >&2
done
echo

if [ $quick = 0 ]; then
    echo "## linux64 cdylib sizes per release-profile variant (cargo build --release, cold)"
    echo
    echo "| variant | settings | VcmQuarterCar | AdrcController | PidController | RoadProfile | build [s] |"
    echo "|---|---|---|---|---|---|---|"
    # name|environment (the project's release profile: panic = unwind, debug = false,
    # strip = symbols, no LTO setting (thin-local), 16 codegen units, opt-level 3)
    variants=(
        "release|"
        "strip=none|CARGO_PROFILE_RELEASE_STRIP=none"
        "lto=thin|CARGO_PROFILE_RELEASE_LTO=thin"
        "lto=fat|CARGO_PROFILE_RELEASE_LTO=fat"
        "cgu=1|CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1"
        "lto=fat,cgu=1|CARGO_PROFILE_RELEASE_LTO=fat CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1"
        "opt=s|CARGO_PROFILE_RELEASE_OPT_LEVEL=s"
        "lto=fat,cgu=1,opt=s|CARGO_PROFILE_RELEASE_LTO=fat CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 CARGO_PROFILE_RELEASE_OPT_LEVEL=s"
        # The FMU crates are crate-type ["cdylib", "rlib"]; for a crate that also produces an
        # rlib cargo passes no -C lto, so the LTO rows above leave the FMU crate's own code as
        # it is. Built as a cdylib only (cargo rustc --crate-type cdylib), LTO applies:
        "cdylib-only|"
        "cdylib-only,lto=fat|CARGO_PROFILE_RELEASE_LTO=fat"
        "cdylib-only,lto=fat,cgu=1|CARGO_PROFILE_RELEASE_LTO=fat CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1"
    )
    for v in "${variants[@]}"; do
        name=${v%%|*} settings=${v#*|}
        dir=target/size-variants/$name
        rm -rf "$dir"
        start=$(date +%s.%N)
        if [[ $name == cdylib-only* ]]; then
            for crate in vcm_quarter_car adrc_controller pid_controller road_profile; do
                env $settings CARGO_TARGET_DIR="$dir" cargo rustc --quiet --release -p $crate --crate-type cdylib
            done
        else
            env $settings CARGO_TARGET_DIR="$dir" cargo build --quiet --release \
                -p vcm_quarter_car -p adrc_controller -p pid_controller -p road_profile
        fi
        seconds=$(echo "$(date +%s.%N) - $start" | bc)
        how=${settings:-(as Cargo.toml)}
        [[ $name == cdylib-only* ]] && how="$how, cargo rustc --crate-type cdylib"
        row="| $name | $how |"
        sizes=""
        for crate in vcm_quarter_car adrc_controller pid_controller road_profile; do
            size=$(stat -c %s "$dir/release/lib$crate.so")
            row="$row $size |" sizes="$sizes $size"
        done
        printf '%s %.0f |\n' "$row" "$seconds"
        echo "RESULT variant $name$sizes $seconds" >&2
    done
    echo
fi

echo "## Start-up: fmi2Instantiate to the first fmi2DoStep returned [us] ($repeats instances each)"
echo
echo "| FMU | first in process | median (min..max) of the others | instantiate | setup + init | first doStep |"
echo "|---|---|---|---|---|---|"
for id in $fmus; do
    dir="$work/$id"; mkdir -p "$dir"; (cd "$dir" && unzip -q "$fmu_dir/$id.fmu")
    guid=$(grep -o 'guid="[^"]*"' "$dir/modelDescription.xml" | head -1 | cut -d'"' -f2)
    out=$("$work/startup" "$dir" "$id" "$guid" time "$repeats")
    read -r _ _ first _ _ _ _ _ _ <<<"$(grep '^first' <<<"$out")"
    read -r _ _ med lo hi _ inst _ init _ step <<<"$(grep '^rest' <<<"$out")"
    us() { echo "scale=2; $1 / 1000" | bc; }
    echo "| $id | $(us "$first") | $(us "$med") ($(us "$lo")..$(us "$hi")) | $(us "$inst") | $(us "$init") | $(us "$step") |"
    echo "RESULT startup_ns $id $first $med $lo $hi $inst $init $step" >&2
done
echo

echo "## Heap per instance (valgrind memcheck, 1 vs $((1 + extra)) instances) [bytes]"
echo
echo "| FMU | held per instance | allocated per instance (total) | allocations per instance |"
echo "|---|---|---|---|"
for id in $fmus; do
    dir="$work/$id"
    guid=$(grep -o 'guid="[^"]*"' "$dir/modelDescription.xml" | head -1 | cut -d'"' -f2)
    summary() { # instances -> "in_use allocs bytes"
        valgrind "$work/startup" "$dir" "$id" "$guid" heap "$1" 2>&1 >/dev/null | tr -d , | awk '
            /in use at exit:/ {u = $(NF - 4)} /total heap usage:/ {a = $(NF - 6); b = $(NF - 2)}
            END {print u, a, b}'
    }
    read -r u1 a1 b1 <<<"$(summary 1)"
    read -r u2 a2 b2 <<<"$(summary $((1 + extra)))"
    held=$(( (u2 - u1) / extra )) allocated=$(( (b2 - b1) / extra )) allocs=$(( (a2 - a1) / extra ))
    echo "| $id | $held | $allocated | $allocs |"
    echo "RESULT heap $id $held $allocated $allocs" >&2
done
