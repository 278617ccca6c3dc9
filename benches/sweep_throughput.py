"""Sweep throughput: cases per second of tools/sweep.py's engines on the default study's cases,
on 1, 2 and all workers, against the floor of the FMUs themselves.

    .venv/bin/python benches/sweep_throughput.py [--samples 500] [--repeats 3] [--quick]
    .venv/bin/python benches/sweep_throughput.py --study whole --engines fmu --workers 2 \
        --samples 2000 [--baseline DIR]

(`cargo xtask package --host-only`, `cargo build --release -p cosim_master --bin sweep_cases`
first; gcc.) Not part of the test run; tests/python/test_benchmarks.py runs it once with
--quick.

- The study is studies/robustness.toml's 1 s cases, its step and bump scenarios, with
  `--samples` samples (8 cases each: unsaturated and at 24 V, ADRC and PID; 1 s of closed loop
  at 1 ms), or with `--study whole` the whole study, its three scenarios (12 cases per sample;
  the third, iso_c, 2 s on the ISO 8608 road). Each is run with `run_study` on a LocalCluster
  of N worker processes (N = 1, 2 and the core count, or `--workers`) into a fresh directory;
  the rate is the cases written per second after the cluster started (`info["rate"]`: results
  written, CSV included).
- Engines: `fmu` (the Rust co-simulation master, cosim_master, in each worker) and `native`
  (sweep_cases, the library's loop), or those of `--engines`.
- `--baseline DIR`: another build to compare with in the same run (DIR/fmu with its FMUs,
  DIR/cosim_master, DIR/sweep_cases), each repeat running it right after this one; the ratio
  printed is this build's rate over the baseline's, the median of the repeats' ratios.
- The floor: benches/c/scaling.c, a plain C host, runs the ADRC loop of RoadProfile,
  AdrcController and VcmQuarterCar for 1 s of bump (the FMUs' C functions in tools/cosim.py's
  call sequence, no initialisation, nothing recorded): 1e9 / (its ns per run) cases per second
  per core. The ratio printed is the floor times the workers, over the engine's rate.

Ratios are taken within one run (the machines are noisy); each figure is the median of the
repeats. The last line is `JSON {...}` with every figure.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(ROOT / "benches"))
import sweep  # noqa: E402
from scaling import build_fmu_host  # noqa: E402


def floor_ns(fmu_dir: Path, work: Path, runs: int) -> float:
    """Median ns of one 1 s ADRC bump loop in the plain C host (scaling.py's)."""
    host, dirs, guids = build_fmu_host(fmu_dir, work)
    out = subprocess.run([str(host), *dirs, *guids, "bump", "1", str(runs)], capture_output=True, text=True,
                         check=True).stdout
    ns = [float(line.split()[3]) for line in out.splitlines() if line.startswith("run ")]
    return statistics.median(ns[1:] if len(ns) > 1 else ns)


def study_file(work: Path, samples: int, whole: bool) -> Path:
    """The default study with `samples` samples: its 1 s cases (step and bump, 8 cases per
    sample), or whole (its three scenarios, 12 per sample)."""
    text = (ROOT / "studies/robustness.toml").read_text()
    edits = [("samples = 100\n", f"samples = {samples}\n")]
    if not whole:
        edits.append(('scenarios = ["step", "bump", "iso_c"]\n', 'scenarios = ["step", "bump"]\n'))
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new)
    path = work / f"robustness_{'whole' if whole else '1s'}_{samples}.toml"
    path.write_text(text)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu-dir", type=Path, default=Path(os.environ.get("FMU_DIR", ROOT / "target/fmu")))
    parser.add_argument("--samples", type=int, default=1000, help="samples of the study (8 or 12 cases each)")
    parser.add_argument("--study", choices=("1s", "whole"), default="1s",
                        help="the default study's 1 s cases (step, bump) or the whole study (and iso_c)")
    parser.add_argument("--engines", default="fmu,native", help="comma-separated: fmu, native")
    parser.add_argument("--workers", default=None, help="comma-separated worker counts (default 1, 2, cores)")
    parser.add_argument("--baseline", type=Path, default=None,
                        help="another build (DIR/fmu, DIR/cosim_master, DIR/sweep_cases) run alternately")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="1 repeat, 20 samples, 1 worker")
    args = parser.parse_args()
    workers = sorted({1, 2, os.cpu_count() or 1})
    if args.workers:
        workers = [int(n) for n in args.workers.split(",")]
    engines = args.engines.split(",")
    if args.quick:
        args.repeats, args.samples, workers = 1, 20, [1]
    work = Path(tempfile.mkdtemp(prefix="sweep_throughput_"))
    floor = floor_ns(args.fmu_dir, work, 11 if not args.quick else 3)
    per_core = 1e9 / floor
    path = study_file(work, args.samples, args.study == "whole")
    # This build's engines are run_study's (SWEEP_MASTER_BIN, SWEEP_NATIVE_BIN or target/release).
    builds = {"this": (sweep.load_study(path, args.fmu_dir), None)}
    if args.baseline:
        builds["baseline"] = (sweep.load_study(path, args.baseline / "fmu"), args.baseline)
    study = builds["this"][0]
    print(f"floor: {floor / 1e3:.1f} us per 1 s case in the C host, {per_core:.0f} cases/s per core")
    print(f"study: {study.name}, {args.study}: {study.total} cases; median of {args.repeats} repeats")
    figures = {"floor_ns": floor, "floor_cases_per_s_per_core": per_core, "cases": study.total,
               "study": args.study, "engines": {}}
    print(f"{'engine':8s} {'workers':>7s} {'cases/s':>10s} {'floor x workers / rate':>22s}"
          + (f" {'baseline cases/s':>16s} {'this / baseline':>15s}" if args.baseline else ""))
    for engine in engines:
        for n in workers:
            rates = {build: [] for build in builds}
            for r in range(args.repeats):
                for build, (study, bin_dir) in builds.items():
                    out = work / f"{engine}_{n}_{r}_{build}"
                    bins = {"master_bin": bin_dir / "cosim_master", "native_bin": bin_dir / "sweep_cases"} if bin_dir else {}
                    info = sweep.run_study(study, out, engine=engine, workers=n, progress=False, **bins)
                    assert info["ran"] == study.total, info
                    rates[build].append(info["rate"])
            rate = statistics.median(rates["this"])
            ratio = per_core * n / rate
            entry = {"cases_per_s": rate, "rates": rates["this"], "floor_ratio": ratio}
            line = f"{engine:8s} {n:7d} {rate:10.0f} {ratio:22.2f}"
            if args.baseline:
                speedup = statistics.median(a / b for a, b in zip(rates["this"], rates["baseline"]))
                entry |= {"baseline_cases_per_s": statistics.median(rates["baseline"]),
                          "baseline_rates": rates["baseline"], "speedup": speedup}
                line += f" {entry['baseline_cases_per_s']:16.0f} {speedup:15.2f}"
            figures["engines"].setdefault(engine, {})[str(n)] = entry
            print(line)
    print("JSON " + json.dumps(figures))


if __name__ == "__main__":
    main()
