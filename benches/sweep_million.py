"""A million cases on one machine: studies/robustness_1m.toml through the fmu engine into
Parquet, with the memory of the client and of the workers as the study grows.

    .venv/bin/python benches/sweep_million.py [--cases 1000000] [--workers 2] [--out DIR]

(`cargo xtask package --host-only`, `cargo build --release -p cosim_master` first.) Not part
of the test run (about four minutes here).

- The study is studies/robustness_1m.toml (125000 samples of the default study's step and bump,
  unsaturated and at 24 V, ADRC and PID: 10^6 cases), or its first `--cases` (fewer samples),
  run by `sweep.run_study(..., format="parquet")` on a LocalCluster of `--workers` processes.
- Memory: the resident set (RSS) of the client (this process), of each dask worker process
  and of each worker's cosim_master, when 10^4, 10^5 and 10^6 cases are written (psutil).
- Then `sweep.summarize` on the 10^6 rows: its seconds (the tables and the box plots).

The last line is `JSON {...}` with every figure.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import psutil

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import sweep  # noqa: E402

CHECKPOINTS = (10_000, 100_000, 1_000_000)


def rss_mib():
    """MiB resident: the client, and every worker and master process below it."""
    me = psutil.Process()
    workers, masters = [], []
    for child in me.children(recursive=True):
        try:
            cmd = " ".join(child.cmdline())
            rss = child.memory_info().rss / 2**20
        except psutil.Error:
            continue
        if "cosim_master" in cmd:
            masters.append(rss)
        elif "distributed" in cmd or "multiprocessing" in cmd or "spawn" in cmd:
            workers.append(rss)
    return {"client": me.memory_info().rss / 2**20, "workers": sorted(workers), "masters": sorted(masters)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu-dir", type=Path, default=Path(os.environ.get("FMU_DIR", ROOT / "target/fmu")))
    parser.add_argument("--cases", type=int, default=1_000_000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None, help="results directory (default: a temporary one)")
    args = parser.parse_args()
    text = (ROOT / "studies/robustness_1m.toml").read_text()
    samples = -(-args.cases // 8)
    work = Path(tempfile.mkdtemp(prefix="sweep_million_"))
    study_path = work / "study.toml"
    study_path.write_text(text.replace("samples = 125000\n", f"samples = {samples}\n"))
    study = sweep.load_study(study_path, args.fmu_dir)
    out = args.out or work / "out"
    if out.exists():
        shutil.rmtree(out)
    memory = {}

    def on_progress(ran):
        for c in CHECKPOINTS:
            if ran >= c and c not in memory:
                memory[c] = rss_mib()
                print(f"{c:>9d} cases: client {memory[c]['client']:.0f} MiB, workers "
                      f"{', '.join(f'{m:.0f}' for m in memory[c]['workers'])} MiB, masters "
                      f"{', '.join(f'{m:.0f}' for m in memory[c]['masters'])} MiB", flush=True)

    started = time.perf_counter()
    info = sweep.run_study(study, out, engine="fmu", workers=args.workers, progress=False, format="parquet",
                           on_progress=on_progress)
    wall = time.perf_counter() - started
    print(f"{info['ran']} cases in {wall:.0f} s ({info['startup']:.1f} s starting the cluster): "
          f"{info['rate']:.0f} cases/s", flush=True)
    t = time.perf_counter()
    sweep.summarize(out)
    summary_s = time.perf_counter() - t
    size = sum(p.stat().st_size for p in (out / sweep.PARQUET_DIR).glob("*.parquet"))
    print(f"summary and plots of {info['ran']} rows: {summary_s:.1f} s; results {size / 2**20:.0f} MiB of Parquet")
    figures = {"cases": info["ran"], "seconds": wall, "startup": info["startup"], "rate": info["rate"],
               "summary_seconds": summary_s, "parquet_mib": size / 2**20,
               "rss_mib": {str(k): v for k, v in memory.items()}}
    print("JSON " + json.dumps(figures))


if __name__ == "__main__":
    main()
