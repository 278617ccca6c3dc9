"""Smoke test of the benchmark scripts: each runs once in its quickest mode, exits 0 and prints
every figure it promises, each a positive finite number. No timing is asserted (the machines
are noisy; the figures themselves are in BENCHMARKS.md); what is
asserted is what holds exactly: the split's parts add up to the total, the FMU loop's heap does
not grow, the native trace's heap grows with the number of samples. The criterion benches run
once each in `cargo xtask test` (`cargo test --bench step_cost`).
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys

import pytest

TIMEOUT = 600


def run(project_root, *command):
    done = subprocess.run([str(c) for c in command], cwd=project_root, capture_output=True, text=True,
                          timeout=TIMEOUT)
    assert done.returncode == 0, f"{command} failed ({done.returncode}):\n{done.stdout}\n{done.stderr}"
    return done.stdout, done.stderr


def json_line(stdout):
    lines = [line for line in stdout.splitlines() if line.startswith("JSON ")]
    assert len(lines) == 1, stdout
    return json.loads(lines[0][5:])


def positive(value):
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


def check_summary(s, allow_zero=False):
    for key in ("median", "min", "max"):
        assert math.isfinite(s[key]) and (s[key] >= 0 if allow_zero else s[key] > 0), s
    assert s["min"] <= s["median"] <= s["max"], s


def test_fmpy_split(project_root, fmu_dir):
    stdout, _ = run(project_root, sys.executable, "benches/fmpy_split.py", "--quick", "--fmu-dir", fmu_dir)
    result = json_line(stdout)
    assert result["repeats"] == 1 and result["steps"] > 0
    for plant in ("ours", "pythonfmu"):
        for variant in ("cosim", "fmpy", "ctypes", "native"):
            check_summary(result["per_step_us"][f"{plant}.{variant}"])
        split = result["split_us"][plant]
        total = result["per_step_us"][f"{plant}.cosim"]["median"]
        parts = ("fmus", "ctypes_boundary", "fmpy_wrappers", "cosim_helpers")
        assert all(math.isfinite(split[p]["median"]) for p in parts)
        # One repeat: the parts are differences of the four variants' times and add up to the total.
        assert math.isclose(sum(split[p]["median"] for p in parts), total, rel_tol=1e-9)
        # The FMUs' part is the native variant's own time, measured in another run than the
        # total: under load it can exceed it (measured once, 106 against 74 us), so only its sign
        # is asserted; comparing the two would be a timed assertion.
        assert split["fmus"]["median"] > 0
        assert math.isclose(split["python_ctypes_overhead"]["median"] + split["fmus"]["median"], total, rel_tol=1e-9)
    for variant in ("cosim", "fmpy", "ctypes", "native"):
        check_summary(result["ratio"][f"pythonfmu/ours.{variant}"])


def test_scaling(project_root, fmu_dir):
    stdout, _ = run(project_root, sys.executable, "benches/scaling.py", "--quick", "--fmu-dir", fmu_dir)
    figures = json_line(stdout)["figures"]
    for engine in ("native", "native-reused", "fmu", "fmu-ftz"):
        for scenario in ("cam", "bump"):
            for seconds in (1, 10, 100):
                f = figures[f"{engine}.{scenario}.{seconds}"]
                check_summary(f["ms_per_simulated_s"])
                check_summary(f["ratio_to_1s"])
                check_summary(f["maxrss_kib"])
                check_summary(f["heap_bytes"], allow_zero=engine.startswith("fmu"))
                if engine.startswith("fmu"):
                    assert f["heap_bytes"]["max"] == 0, f  # the FMU loop allocates nothing
            # The native loop returns its trace: one Sample per step, 100x the samples for 100 s.
            heap = [figures[f"native.{scenario}.{s}"]["heap_bytes"]["median"] for s in (1, 100)]
            assert 99 < heap[1] / heap[0] < 101, heap
    # The bump decays to subnormal doubles by 100 s; flushed, they are zero.
    assert 0 < abs(figures["fmu.bump.100"]["x_end"]) < 2.2250738585072014e-308, figures["fmu.bump.100"]
    assert figures["fmu-ftz.bump.100"]["x_end"] == 0.0, figures["fmu-ftz.bump.100"]
    assert figures["fmu-ftz.cam.1"]["x_end"] == figures["fmu.cam.1"]["x_end"]  # nothing to flush on the cam


def test_size_startup(project_root, fmu_dir):
    for tool in ("gcc", "valgrind", "unzip"):
        assert shutil.which(tool), f"{tool} is required (cargo xtask setup installs it)"
    _, stderr = run(project_root, "benches/size_startup.sh", "--quick", fmu_dir)
    results = [line.split()[1:] for line in stderr.splitlines() if line.startswith("RESULT ")]
    kinds = {"fmu_size": 2, "startup_ns": 7, "heap": 3}
    for kind, count in kinds.items():
        rows = {r[1]: r[2:] for r in results if r[0] == kind}
        assert set(rows) == {"VcmQuarterCar", "AdrcController", "PidController", "RoadProfile"}, (kind, rows)
        for fmu, values in rows.items():
            assert len(values) == count and all(positive(float(v)) for v in values), (kind, fmu, values)


def test_call_cost(project_root, fmu_dir):
    for tool in ("gcc", "valgrind", "unzip"):
        assert shutil.which(tool), f"{tool} is required (cargo xtask setup installs it)"
    stdout, _ = run(project_root, "benches/call_cost.sh", fmu_dir)
    lines = re.findall(r"^(\w+): (\d+) instructions per set\+doStep\+get$", stdout, re.M)
    assert {name for name, _ in lines} == {"VcmQuarterCar", "PidController", "AdrcController"}, stdout
    assert all(int(n) > 0 for _, n in lines), stdout
    floor = re.search(r"^floor .*: (\d+) instructions per set\+doStep\+get$", stdout, re.M)
    assert floor and 0 < int(floor.group(1)) < min(int(n) for _, n in lines), stdout
    road = dict(re.findall(r"^RoadProfile, (ISO 8608 road|half-sine bump).*: (\d+) instructions per doStep\+get$", stdout,
                           re.M))
    assert set(road) == {"ISO 8608 road", "half-sine bump"} and all(int(n) > 0 for n in road.values()), stdout


def test_call_time(project_root, fmu_dir):
    for tool in ("gcc", "unzip"):
        assert shutil.which(tool), f"{tool} is required (cargo xtask setup installs it)"
    _, stderr = run(project_root, "benches/call_time.sh", "--quick", fmu_dir)
    rows = {r[2]: [float(v) for v in r[3:]] for r in (line.split() for line in stderr.splitlines())
            if r[:2] == ["RESULT", "call_time"]}
    assert set(rows) == {"floor", "VcmQuarterCar", "PidController", "AdrcController"}, stderr
    for name, (median, low, high, ratio, ratio_low, ratio_high) in rows.items():
        assert 0 < low <= median <= high and 0 < ratio_low <= ratio <= ratio_high, (name, rows[name])
    assert rows["floor"][3:] == [1.0, 1.0, 1.0], rows["floor"]  # the floor over itself


def test_call_cost_split(project_root):
    for tool in ("gcc", "valgrind", "callgrind_annotate"):
        assert shutil.which(tool), f"{tool} is required (cargo xtask setup installs valgrind)"
    stdout, _ = run(project_root, "benches/call_cost_split.sh")
    lines = re.findall(r"^(\w+): (\d+) instructions per (?:set\+)?doStep\+get: model (\d+), layer (-?\d+)$", stdout,
                       re.M)
    assert {name for name, *_ in lines} == {"VcmQuarterCar", "PidController", "AdrcController", "RoadProfile"}, stdout
    for name, total, model, layer in lines:
        # The two parts are counted apart and must add up (to rounding) and both be real work.
        assert int(model) > 0 and int(layer) > 0 and abs(int(model) + int(layer) - int(total)) <= 1, stdout


def test_adrc_histogram(project_root):
    for tool in ("valgrind",):
        assert shutil.which(tool), f"{tool} is required (cargo xtask setup installs it)"
    stdout, _ = run(project_root, "benches/adrc_histogram.sh")
    for scenario in ("step", "bump", "cam", "iso"):
        row = re.search(rf"^\| {scenario} \| (\d+) \| (\d+) \| (\d+) \| (\d+) \| (\d+) \|", stdout, re.M)
        assert row, stdout
        samples, low, median, p99, high = map(int, row.groups())
        assert samples > 0 and 0 < low <= median <= p99 <= high, row.group(0)


def test_sweep_throughput(project_root, fmu_dir):
    stdout, _ = run(project_root, sys.executable, "benches/sweep_throughput.py", "--quick", "--fmu-dir", fmu_dir)
    result = json_line(stdout)
    assert positive(result["floor_ns"]) and positive(result["floor_cases_per_s_per_core"])
    assert result["cases"] == 160
    for engine in ("fmu", "native"):
        figure = result["engines"][engine]["1"]
        assert positive(figure["cases_per_s"]) and positive(figure["floor_ratio"]), figure
        assert figure["floor_ratio"] == pytest.approx(result["floor_cases_per_s_per_core"] / figure["cases_per_s"])
