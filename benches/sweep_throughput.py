"""Sweep throughput: cases per second of tools/sweep.py's engines on the default study's cases,
on 1, 2 and all workers, against the floor of the FMUs themselves.

    .venv/bin/python benches/sweep_throughput.py [--samples 500] [--repeats 3] [--quick]

(`cargo xtask package --host-only`, `cargo build --release -p cosim_master --bin sweep_cases`
first; gcc.) Not part of the test run; tests/python/test_benchmarks.py runs it once with
--quick.

- The study is studies/robustness.toml's 1 s cases, its step and bump scenarios, with
  `--samples` samples (8 cases each: unsaturated and at 24 V, ADRC and PID; 1 s of closed loop
  at 1 ms; its third scenario, 2 s on the ISO road, is left out: summing the road's 200
  harmonics at every step costs more than the loop itself), run with `run_study` on a LocalCluster of N worker processes (N = 1, 2 and
  the core count) into a fresh directory; the rate is the cases written per second after the
  cluster started (`info["rate"]`: results written, CSV included).
- Engines: `fmu` (the Rust co-simulation master, cosim_master, in each worker) and `native`
  (sweep_cases, the library's loop).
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


def study_file(work: Path, samples: int) -> Path:
    """The default study's 1 s cases: its step and bump scenarios (8 cases per sample)."""
    text = (ROOT / "studies/robustness.toml").read_text()
    for old, new in (("samples = 100\n", f"samples = {samples}\n"),
                     ('scenarios = ["step", "bump", "iso_c"]\n', 'scenarios = ["step", "bump"]\n')):
        assert old in text, old
        text = text.replace(old, new)
    path = work / f"robustness_1s_{samples}.toml"
    path.write_text(text)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu-dir", type=Path, default=Path(os.environ.get("FMU_DIR", ROOT / "target/fmu")))
    parser.add_argument("--samples", type=int, default=1000, help="samples of the study (8 cases each)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="1 repeat, 20 samples, 1 worker")
    args = parser.parse_args()
    workers = sorted({1, 2, os.cpu_count() or 1})
    if args.quick:
        args.repeats, args.samples, workers = 1, 20, [1]
    work = Path(tempfile.mkdtemp(prefix="sweep_throughput_"))
    floor = floor_ns(args.fmu_dir, work, 11 if not args.quick else 3)
    per_core = 1e9 / floor
    study = sweep.load_study(study_file(work, args.samples), args.fmu_dir)
    print(f"floor: {floor / 1e3:.1f} us per 1 s case in the C host, {per_core:.0f} cases/s per core")
    print(f"study: {study.total} cases; median of {args.repeats} repeats")
    figures = {"floor_ns": floor, "floor_cases_per_s_per_core": per_core, "cases": study.total, "engines": {}}
    print(f"{'engine':8s} {'workers':>7s} {'cases/s':>10s} {'floor x workers / rate':>22s}")
    for engine in ("fmu", "native"):
        for n in workers:
            rates = []
            for r in range(args.repeats):
                out = work / f"{engine}_{n}_{r}"
                info = sweep.run_study(study, out, engine=engine, workers=n, progress=False)
                assert info["ran"] == study.total, info
                rates.append(info["rate"])
            rate = statistics.median(rates)
            ratio = per_core * n / rate
            figures["engines"].setdefault(engine, {})[str(n)] = {"cases_per_s": rate, "rates": rates,
                                                                 "floor_ratio": ratio}
            print(f"{engine:8s} {n:7d} {rate:10.0f} {ratio:22.2f}")
    print("JSON " + json.dumps(figures))


if __name__ == "__main__":
    main()
