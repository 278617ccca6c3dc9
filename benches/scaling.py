"""Closed-loop cost against the simulated duration (1 s, 10 s, 100 s): time per simulated second
and memory, for the native Rust loop and for the FMUs through a C host.

    .venv/bin/python benches/scaling.py [--fmu-dir target/fmu] [--repeats 7] [--quick]

(`cargo xtask package --host-only` first; cargo and gcc.) Not part of the test run; the smoke
test tests/python/test_benchmarks.py runs it once with --quick (1 repeat, and the example built
in the dev profile, which `cargo test` has already built).

- native: examples/scaling.rs, `vcm_adrc::simulate::simulate` with the ADRC, which returns the
  whole trace (one `Sample` per 1 ms step), so its heap grows with the duration by design;
  the example counts the heap it holds at its peak with a counting global allocator.
  A new trace's pages are faulted in by the kernel as the loop first writes them (about one
  fault per 4 KiB, 26 bytes of trace per simulated ms).
- native-reused: the same with glibc told to keep freed memory (MALLOC_MMAP_THRESHOLD_ and
  MALLOC_TRIM_THRESHOLD_ at 1 GiB), so the timed run writes its trace into pages the untimed
  run already faulted in: the loop's own cost without the page faults.
- fmu: benches/c/scaling.c, RoadProfile + AdrcController + VcmQuarterCar through the C ABI with
  tools/cosim.py's call sequence (benches/c/loop_native.c), no trace kept; it reports the
  process's malloc'd bytes (mallinfo2, with glibc's per-thread cache off so that freed blocks
  count as free) after initialisation and after the last step.
- fmu-ftz: the same with the SSE flush-to-zero and denormals-are-zero bits set in the host's
  thread (SCALING_FLUSH_SUBNORMALS=1, x86-64): a subnormal double is then read and written as
  zero. It measures what subnormal arithmetic costs once the bump's state has decayed below
  2.2e-308 m; it is not a setting for simulations.

Scenarios as in tools/cosim.py, with the duration replaced: `cam` (the cam keeps turning,
saturated at 24 V) and `bump` (the road is flat after the bump at 0.1 s, so the state decays
towards zero). Each process does one untimed run and one timed run (the loop alone, from
inside the process); a repeat runs every (engine, scenario, duration) process once, and ratios
(10 s / 1 s, 100 s / 1 s, of the time per simulated second) are taken within a repeat.
Per process, /usr/bin/time gives the peak RSS and the minor page faults.

The last line is `JSON {...}` with every figure, for tests/python/test_benchmarks.py.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DURATIONS = (1, 10, 100)
SCENARIOS = ("cam", "bump")
ENGINES = ("native", "native-reused", "fmu", "fmu-ftz")
# glibc keeps freed memory (no trimming, no mmap per block): the timed run reuses the pages the
# untimed run faulted in.
REUSE = {"MALLOC_MMAP_THRESHOLD_": str(2**30), "MALLOC_TRIM_THRESHOLD_": str(2**30)}
FMUS = ("RoadProfile", "AdrcController", "VcmQuarterCar")


def run(command: list[str], env: dict | None = None) -> tuple[str, int, int]:
    """Runs `command` under /usr/bin/time; returns its stdout, its peak RSS [KiB] and its minor
    page faults. (Not os.wait4 from here: a child's ru_maxrss starts from the RSS of the process
    that forked it, this Python, which is larger than the benchmark.)"""
    with tempfile.NamedTemporaryFile("r") as usage:
        out = subprocess.run(["/usr/bin/time", "-f", "%M %R", "-o", usage.name, *command], env=env,
                             capture_output=True, text=True)
        if out.returncode:
            raise SystemExit(f"{command} failed ({out.returncode}): {out.stderr}")
        maxrss, minflt = (int(x) for x in usage.read().split())
        return out.stdout, maxrss, minflt


def parse_run(text: str) -> dict:
    fields = text.split()
    assert fields[0] == "run", text
    return {fields[i]: float(fields[i + 1]) for i in range(2, len(fields) - 1, 2)}


def summary(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def fmt(s, digits=3):
    return f"{s['median']:.{digits}g} ({s['min']:.{digits}g}..{s['max']:.{digits}g})"


def build_fmu_host(fmu_dir: Path, work: Path) -> tuple[Path, list[str], list[str]]:
    """benches/c/scaling.c compiled in `work`, with the three FMUs unzipped beside it: the host,
    their directories and their GUIDs, in FMUS order (its arguments)."""
    import fmpy
    headers = Path(fmpy.__file__).parent / "c-code"
    host = work / "scaling"
    subprocess.run(["gcc", "-std=c99", "-O2", "-I", str(headers), str(ROOT / "benches/c/scaling.c"),
                    str(ROOT / "benches/c/loop_native.c"), "-o", str(host), "-ldl", "-lm"], check=True)
    dirs, guids = [], []
    for name in FMUS:
        with zipfile.ZipFile(fmu_dir / f"{name}.fmu") as z:
            z.extractall(work / name)
            guids.append(re.search(r'guid="([^"]*)"', z.read("modelDescription.xml").decode()).group(1))
        dirs.append(str(work / name))
    return host, dirs, guids


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu-dir", type=Path, default=Path(os.environ.get("FMU_DIR", ROOT / "target/fmu")))
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--cargo-profile", default="release", help="profile of examples/scaling (release or dev)")
    parser.add_argument("--quick", action="store_true", help="1 repeat, the example in the dev profile")
    args = parser.parse_args()
    if args.quick:
        args.repeats, args.cargo_profile = 1, "dev"

    cargo = os.environ.get("CARGO", "cargo")
    subprocess.run([cargo, "build", "--quiet", "--profile", args.cargo_profile, "--example", "scaling"], cwd=ROOT,
                   check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    native = (ROOT / target / ("debug" if args.cargo_profile == "dev" else args.cargo_profile) / "examples/scaling")

    work = Path(tempfile.mkdtemp(prefix="scaling_"))
    try:
        host, dirs, guids = build_fmu_host(args.fmu_dir, work)
        env = dict(os.environ, GLIBC_TUNABLES="glibc.malloc.tcache_count=0")

        rows = {(e, s, d): [] for e in ENGINES for s in SCENARIOS for d in DURATIONS}
        for _ in range(args.repeats):
            for engine in ENGINES:
                for scenario in SCENARIOS:
                    for d in DURATIONS:
                        if engine.startswith("native"):
                            env_native = dict(os.environ, **REUSE) if engine == "native-reused" else None
                            text, maxrss, minflt = run([str(native), scenario, str(d), "1"], env_native)
                        else:
                            env_fmu = dict(env, SCALING_FLUSH_SUBNORMALS="1") if engine == "fmu-ftz" else env
                            text, maxrss, minflt = run([str(host), *dirs, *guids, scenario, str(d), "1"], env_fmu)
                        r = parse_run(text)
                        r["maxrss_kib"], r["minflt"] = maxrss, minflt
                        rows[engine, scenario, d].append(r)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    result = {"repeats": args.repeats, "cargo_profile": args.cargo_profile, "figures": {}}
    print(f"closed loop (ADRC, 1 ms) for 1, 10, 100 s simulated; {args.repeats} repeat(s), median (min..max); "
          f"examples/scaling in the {args.cargo_profile} profile")
    print("engine        scenario  T[s]  ms per simulated s   ratio to 1 s          heap [bytes]            "
          "maxrss [KiB]   minor faults")
    for engine in ENGINES:
        for scenario in SCENARIOS:
            base = rows[engine, scenario, 1]
            for d in DURATIONS:
                runs = rows[engine, scenario, d]
                per_second = [r["ns"] / 1e6 / d for r in runs]
                ratio = [r["ns"] / d / (b["ns"] / 1) for r, b in zip(runs, base)]
                heap = [r["heap_peak"] for r in runs] if engine.startswith("native") else \
                    [r["heap_end"] - r["heap_init"] for r in runs]
                fig = {"ms_per_simulated_s": summary(per_second), "ratio_to_1s": summary(ratio),
                       "heap_bytes": summary(heap), "maxrss_kib": summary([r["maxrss_kib"] for r in runs]),
                       "minflt": summary([r["minflt"] for r in runs]), "x_end": runs[0]["x"]}
                result["figures"][f"{engine}.{scenario}.{d}"] = fig
                heap_label = "peak" if engine.startswith("native") else "growth"
                print(f"{engine:13s} {scenario:8s} {d:4d}  {fmt(fig['ms_per_simulated_s']):20s} "
                      f"{fmt(fig['ratio_to_1s']):20s}  {heap_label} {fmt(fig['heap_bytes'], 4):18s} "
                      f"{fmt(fig['maxrss_kib'], 4):14s} {fmt(fig['minflt'], 4)}")
    print("JSON " + json.dumps(result))


if __name__ == "__main__":
    main()
