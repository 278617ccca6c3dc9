"""Per-step cost of the scripted fmpy closed loop, split into time inside the FMUs and time in
Python, fmpy and ctypes; and the same loop with the pythonfmu plant instead of VcmQuarterCar.

    .venv/bin/python benches/fmpy_split.py [--fmu-dir target/fmu] [--repeats 11] [--steps 2000] [--quick]

(`cargo xtask package --host-only` first; gcc for benches/c/loop_native.c; pythonfmu from .venv
builds tools/third_party/quarter_car_plant.py.) Not part of the test run; the smoke test
tests/python/test_benchmarks.py runs it once with --quick.

The loop is tools/cosim.py's Gauss-Seidel master: RoadProfile (the bump), AdrcController and a
plant, 1 ms, 11 FMI calls per step (see benches/c/loop_native.c for the list). Each repeat runs
the same steps of that loop four ways, each on fresh instances from t = 0 (so all four see the
same trajectory; step 0, which pays the plant's one-time matrix exponential, is run untimed):

- cosim:   tools/cosim.py's own `Fmu.get/set/step` (names to value references, one setReal per
           name, fmpy's FMU2Slave underneath): the loop as the project runs it.
- fmpy:    FMU2Slave.getReal/setReal/doStep with the value-reference lists built beforehand.
- ctypes:  the ctypes function objects fmpy's wrappers end in (FMU2Slave._functions[...], with
           fmpy's argtypes), called from Python with ctypes arrays built beforehand.
- native:  the same 11 calls per step from C (benches/c/loop_native.c, compiled to a shared
           library and called once per run through ctypes) on instances fmpy created, in this
           process, with the same function pointers: the time spent inside the FMUs.

The split of the cosim loop's per-step time is then: inside the FMUs = native; the ctypes
boundary = ctypes - native; fmpy's wrappers = fmpy - ctypes; cosim.py's name handling =
cosim - fmpy; Python/ctypes overhead = cosim - native. Every variant's final plant outputs must
equal the cosim variant's bit for bit (the same work was done). Ratios are taken within each
repeat (the variants of one repeat run back to back) and reported as median (min..max) over the
repeats. The garbage collector is off while a loop is timed, as in timeit.

The last line is `JSON {...}` with every figure, for tests/python/test_benchmarks.py.
"""
from __future__ import annotations

import argparse
import ctypes
import gc
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

from fmpy import extract, read_model_description  # noqa: E402

import cosim  # noqa: E402

H = cosim.SAMPLE_TIME
SETPOINT = 0.0  # the bump scenario
VARIANTS = ("cosim", "fmpy", "ctypes", "native")


class Instance(cosim.Fmu):
    """cosim.Fmu (its get/set/step are the ones timed) on an FMU extracted once."""

    def __init__(self, unpacked, instance_name, start_values=None):
        super().__init__(None, instance_name, start_values, unpacked=unpacked)

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()


def unpack(path: Path):
    return read_model_description(str(path)), extract(str(path))


def build_native(work: Path) -> ctypes.CDLL:
    import fmpy
    headers = Path(fmpy.__file__).parent / "c-code"
    lib = work / "loop_native.so"
    subprocess.run(["gcc", "-O2", "-shared", "-fPIC", "-I", str(headers), str(ROOT / "benches/c/loop_native.c"),
                    "-o", str(lib)], check=True)
    return ctypes.CDLL(str(lib))


def build_pythonfmu_plant(work: Path) -> Path:
    pythonfmu = shutil.which("pythonfmu", path=str(Path(sys.prefix) / "bin")) or "pythonfmu"
    subprocess.run([pythonfmu, "build", "-f", str(ROOT / "tools/third_party/quarter_car_plant.py"),
                    "--no-external-tool", "-d", str(work)], check=True, capture_output=True)
    return work / "QuarterCarPlant.fmu"


class FmuC(ctypes.Structure):
    _fields_ = [("c", ctypes.c_void_p), ("get_real", ctypes.c_void_p), ("set_real", ctypes.c_void_p),
                ("do_step", ctypes.c_void_p)]


class RefsC(ctypes.Structure):
    _fields_ = [("road_height", ctypes.c_uint), ("plant_road", ctypes.c_uint), ("plant_voltage", ctypes.c_uint),
                ("plant_outputs", ctypes.c_uint * 9), ("ctrl_reference", ctypes.c_uint),
                ("ctrl_measured", ctypes.c_uint), ("ctrl_voltage", ctypes.c_uint)]


def fn(fmu: Instance, name: str):
    return fmu.slave._functions[name]


def fn_address(fmu: Instance, name: str) -> int:
    return ctypes.cast(fn(fmu, name), ctypes.c_void_p).value


def loop_cosim(road, ctrl, plant, k0, steps):
    """tools/cosim.py's loop body (without the trace it keeps)."""
    for k in range(k0, k0 + steps):
        t = k * H
        (xr,) = road.get("road_height")
        plant.set(road_height=xr)
        outputs = plant.get(*cosim.PLANT_OUTPUTS)
        (previous_command,) = ctrl.get("voltage")
        ctrl.set(reference=SETPOINT, measured_displacement=outputs[0])
        ctrl.step(t, H)
        (command,) = ctrl.get("voltage")
        plant.set(voltage=command)
        plant.step(t, H)
        road.step(t, H)
    return outputs


def loop_fmpy(road, ctrl, plant, k0, steps):
    rs, ps, cs = road.slave, plant.slave, ctrl.slave
    vr_xr, vr_pr, vr_pv = [road.vr("road_height")], [plant.vr("road_height")], [plant.vr("voltage")]
    vr_out = [plant.vr(n) for n in cosim.PLANT_OUTPUTS]
    vr_ref, vr_meas, vr_u = [ctrl.vr("reference")], [ctrl.vr("measured_displacement")], [ctrl.vr("voltage")]
    for k in range(k0, k0 + steps):
        t = k * H
        (xr,) = rs.getReal(vr_xr)
        ps.setReal(vr_pr, [xr])
        outputs = ps.getReal(vr_out)
        (previous_command,) = cs.getReal(vr_u)
        cs.setReal(vr_ref, [SETPOINT])
        cs.setReal(vr_meas, [outputs[0]])
        cs.doStep(t, H)
        (command,) = cs.getReal(vr_u)
        ps.setReal(vr_pv, [command])
        ps.doStep(t, H)
        rs.doStep(t, H)
    return outputs


def loop_ctypes(road, ctrl, plant, k0, steps):
    uint1, real1 = ctypes.c_uint * 1, ctypes.c_double * 1
    r_c, p_c, c_c = road.slave.component, plant.slave.component, ctrl.slave.component
    r_get, r_step = fn(road, "fmi2GetReal"), fn(road, "fmi2DoStep")
    p_get, p_set, p_step = fn(plant, "fmi2GetReal"), fn(plant, "fmi2SetReal"), fn(plant, "fmi2DoStep")
    c_get, c_set, c_step = fn(ctrl, "fmi2GetReal"), fn(ctrl, "fmi2SetReal"), fn(ctrl, "fmi2DoStep")
    vr_xr, vr_pr, vr_pv = uint1(road.vr("road_height")), uint1(plant.vr("road_height")), uint1(plant.vr("voltage"))
    vr_out = (ctypes.c_uint * 9)(*[plant.vr(n) for n in cosim.PLANT_OUTPUTS])
    vr_ref, vr_meas, vr_u = uint1(ctrl.vr("reference")), uint1(ctrl.vr("measured_displacement")), uint1(ctrl.vr("voltage"))
    xr, out, prev, ref, meas, u = real1(), (ctypes.c_double * 9)(), real1(), real1(SETPOINT), real1(), real1()
    status = 0
    for k in range(k0, k0 + steps):
        t = k * H
        status |= r_get(r_c, vr_xr, 1, xr)
        status |= p_set(p_c, vr_pr, 1, xr)
        status |= p_get(p_c, vr_out, 9, out)
        status |= c_get(c_c, vr_u, 1, prev)
        status |= c_set(c_c, vr_ref, 1, ref)
        meas[0] = out[0]
        status |= c_set(c_c, vr_meas, 1, meas)
        status |= c_step(c_c, t, H, 1)
        status |= c_get(c_c, vr_u, 1, u)
        status |= p_set(p_c, vr_pv, 1, u)
        status |= p_step(p_c, t, H, 1)
        status |= r_step(r_c, t, H, 1)
    if status:
        raise RuntimeError(f"an FMI call returned status bits {status}")
    return list(out)


def make_native_loop(lib):
    f = lib.fmpy_split_loop
    f.restype = ctypes.c_long
    f.argtypes = [ctypes.POINTER(FmuC)] * 3 + [ctypes.POINTER(RefsC), ctypes.c_long, ctypes.c_long, ctypes.c_double,
                                               ctypes.c_double, ctypes.POINTER(ctypes.c_double)]

    def loop_native(road, ctrl, plant, k0, steps):
        def fmu(x):
            return FmuC(x.slave.component, fn_address(x, "fmi2GetReal"), fn_address(x, "fmi2SetReal"),
                        fn_address(x, "fmi2DoStep"))
        refs = RefsC(road.vr("road_height"), plant.vr("road_height"), plant.vr("voltage"),
                     (ctypes.c_uint * 9)(*[plant.vr(n) for n in cosim.PLANT_OUTPUTS]),
                     ctrl.vr("reference"), ctrl.vr("measured_displacement"), ctrl.vr("voltage"))
        out = (ctypes.c_double * 9)()
        args = (fmu(road), fmu(ctrl), fmu(plant), refs)
        return lambda: (f(*args, k0, steps, H, SETPOINT, out), list(out))
    return loop_native


def run_variant(fmus, plant_key, variant, loops, steps):
    """Fresh instances, step 0 untimed, then `steps` timed steps; returns (seconds, final outputs)."""
    road = Instance(fmus["road"], "road", {"profile": 1})
    ctrl = Instance(fmus["ctrl"], "controller", {"sample_time": H})
    plant = Instance(fmus[plant_key], "plant")
    try:
        loop_cosim(road, ctrl, plant, 0, 1)
        if variant == "native":
            call = loops["native"](road, ctrl, plant, 1, steps)
            gc.disable()
            start = time.perf_counter()
            failed, outputs = call()
            elapsed = time.perf_counter() - start
            gc.enable()
            if failed:
                raise RuntimeError(f"native loop: a call failed at step {failed}")
        else:
            gc.disable()
            start = time.perf_counter()
            outputs = loops[variant](road, ctrl, plant, 1, steps)
            elapsed = time.perf_counter() - start
            gc.enable()
        return elapsed, outputs
    finally:
        for x in (road, ctrl, plant):
            x.close()


def summary(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def fmt(s, unit="", digits=3):
    return f"{s['median']:.{digits}g}{unit} ({s['min']:.{digits}g}..{s['max']:.{digits}g})"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu-dir", type=Path, default=Path(os.environ.get("FMU_DIR", ROOT / "target/fmu")))
    parser.add_argument("--repeats", type=int, default=11)
    parser.add_argument("--steps", type=int, default=2000, help="timed steps per run (1 ms each)")
    parser.add_argument("--quick", action="store_true", help="1 repeat of 50 steps (a smoke run)")
    args = parser.parse_args()
    if args.quick:
        args.repeats, args.steps = 1, 50

    work = Path(tempfile.mkdtemp(prefix="fmpy_split_"))
    fmus = {}
    try:
        loops = {"cosim": loop_cosim, "fmpy": loop_fmpy, "ctypes": loop_ctypes,
                 "native": make_native_loop(build_native(work))}
        fmus = {"road": unpack(args.fmu_dir / "RoadProfile.fmu"), "ctrl": unpack(args.fmu_dir / "AdrcController.fmu"),
                "ours": unpack(args.fmu_dir / "VcmQuarterCar.fmu"), "pythonfmu": unpack(build_pythonfmu_plant(work))}
        per_step = {(p, v): [] for p in ("ours", "pythonfmu") for v in VARIANTS}
        for r in range(args.repeats):
            for plant_key in ("ours", "pythonfmu"):
                reference = None
                order = VARIANTS[r % 4:] + VARIANTS[:r % 4]  # rotate, so no variant always runs first
                for variant in order:
                    seconds, outputs = run_variant(fmus, plant_key, variant, loops, args.steps)
                    per_step[plant_key, variant].append(seconds / args.steps * 1e6)
                    if reference is None:
                        reference = outputs
                    elif outputs != reference:
                        raise SystemExit(f"{plant_key}/{variant}: final outputs {outputs} differ from {reference}")
    finally:
        for md_dir in fmus.values():
            shutil.rmtree(md_dir[1], ignore_errors=True)
        shutil.rmtree(work, ignore_errors=True)

    result = {"repeats": args.repeats, "steps": args.steps, "per_step_us": {}, "split_us": {}, "fraction": {},
              "ratio": {}}
    for (plant_key, variant), values in per_step.items():
        result["per_step_us"][f"{plant_key}.{variant}"] = summary(values)
    for plant_key in ("ours", "pythonfmu"):
        t = {v: per_step[plant_key, v] for v in VARIANTS}
        n = len(t["cosim"])
        parts = {
            "fmus": t["native"],
            "ctypes_boundary": [t["ctypes"][i] - t["native"][i] for i in range(n)],
            "fmpy_wrappers": [t["fmpy"][i] - t["ctypes"][i] for i in range(n)],
            "cosim_helpers": [t["cosim"][i] - t["fmpy"][i] for i in range(n)],
            "python_ctypes_overhead": [t["cosim"][i] - t["native"][i] for i in range(n)],
        }
        result["split_us"][plant_key] = {k: summary(v) for k, v in parts.items()}
        result["fraction"][plant_key] = {k: summary([v[i] / t["cosim"][i] for i in range(n)])
                                         for k, v in parts.items()}
    for variant in VARIANTS:
        result["ratio"][f"pythonfmu/ours.{variant}"] = summary(
            [a / b for a, b in zip(per_step["pythonfmu", variant], per_step["ours", variant])])

    print(f"fmpy closed loop (RoadProfile bump + AdrcController + plant, 1 ms): {args.steps} timed steps, "
          f"{args.repeats} repeat(s); median (min..max) over repeats")
    print("per-step time [us]:")
    for key, s in result["per_step_us"].items():
        print(f"  {key:18s} {fmt(s)}")
    for plant_key in ("ours", "pythonfmu"):
        print(f"split of the cosim loop's step, plant = {plant_key} [us, and fraction of the cosim step]:")
        for k, s in result["split_us"][plant_key].items():
            print(f"  {k:24s} {fmt(s)}   {fmt(result['fraction'][plant_key][k], digits=2)}")
    print("pythonfmu plant / VcmQuarterCar, same variant, same repeat:")
    for k, s in result["ratio"].items():
        print(f"  {k:24s} {fmt(s)}")
    print("JSON " + json.dumps(result))


if __name__ == "__main__":
    main()
