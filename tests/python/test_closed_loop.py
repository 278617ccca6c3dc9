"""The FMUs in a scripted fmpy master reproduce the library's native closed loop sample by
sample, and so the paper's relative claims."""
import csv
import os
import subprocess

import numpy as np
import pytest

from cosim import BENCH, BENCH_SENSOR, PLANT_OUTPUTS, SAMPLE_TIME, SCENARIOS, metrics, run_closed_loop


def native_trace(project_root, controller, scenario, h=SAMPLE_TIME):
    """The native run from `closed_loop_trace` at sample time h, as columns."""
    cargo = os.environ.get("CARGO", "cargo")
    out = subprocess.run(
        [cargo, "run", "--quiet", "--release", "--package", "vcm_adrc", "--bin", "closed_loop_trace", "--",
         controller.lower(), scenario, repr(h)],
        cwd=project_root, check=True, capture_output=True, text=True,
    ).stdout
    rows = list(csv.DictReader(out.splitlines()))
    return {key: np.array([float(r[key]) for r in rows]) for key in rows[0]}


@pytest.fixture(scope="module")
def runs(fmu_dir):
    cache = {}

    def run(controller, scenario, master="gauss-seidel", h=SAMPLE_TIME):
        key = (controller, scenario, master, h)
        if key not in cache:
            chosen = {**SCENARIOS, BENCH_SENSOR.name: BENCH_SENSOR, BENCH.name: BENCH}[scenario]
            cache[key] = run_closed_loop(fmu_dir, controller, chosen, master, h)
        return cache[key]

    return run


@pytest.mark.parametrize("scenario", ["step", "bump", "cam", "cam_bench_sensor", "cam_bench"])
@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_gauss_seidel_master_reproduces_the_native_loop_at_every_sample(runs, project_root, controller, scenario):
    cosim = runs(controller, scenario)
    native = native_trace(project_root, controller, scenario)
    assert len(cosim.time) == len(native["time"])
    np.testing.assert_allclose(cosim.time, native["time"], rtol=0, atol=1e-12)
    for name in ("body_displacement", "wheel_displacement", "suspension_deflection", "tire_deflection"):
        worst = np.max(np.abs(cosim.plant[name] - native[name]))
        assert worst <= 1e-12, f"{name}: {worst:e} m"
    # Voltages reach 1240 V, so compare them relative to their scale.
    scale = np.max(np.abs(native["voltage"]))
    assert np.max(np.abs(cosim.voltage - native["voltage"])) <= 1e-12 * scale
    for name in PLANT_OUTPUTS:
        np.testing.assert_allclose(cosim.plant[name], native[name], rtol=1e-9, atol=1e-12, err_msg=name)


def assert_paper_claims(run):
    """The paper's claims on the step and the bump, for any loop: `run(controller, scenario)`
    gives its trace (the Model Exchange tests ask the same of their loops)."""
    step_adrc, step_pid = metrics(run("ADRC", "step")), metrics(run("PID", "step"))
    bump_adrc, bump_pid = metrics(run("ADRC", "bump")), metrics(run("PID", "bump"))
    assert step_adrc["overshoot"] <= 0.2 * step_pid["overshoot"]
    assert step_adrc["settling_time_2"] <= 0.5 * step_pid["settling_time_2"]
    assert step_adrc["rise_time_50"] > step_pid["rise_time_50"]
    assert bump_adrc["peak_body_displacement"] <= 0.17 * bump_pid["peak_body_displacement"]
    assert 1.10 <= bump_adrc["peak_suspension_deflection"] / bump_pid["peak_suspension_deflection"] <= 1.25


def test_paper_claims_hold_in_the_cosimulation(runs):
    assert_paper_claims(runs)


def test_a_parallel_master_adds_one_sample_of_delay(runs):
    # Jacobi: the plant sees the previous command, so its voltage history is the Gauss-Seidel
    # controller's shifted by one sample only at the start; after that the loops diverge.
    gs, jacobi = runs("ADRC", "step"), runs("ADRC", "step", "jacobi")
    # Both controllers see x = 0 at t = 0, so the first command agrees ...
    assert jacobi.voltage[0] == gs.voltage[0]
    # ... but the plant moves only one sample later under Jacobi.
    assert gs.plant["body_displacement"][1] > 0.0
    assert jacobi.plant["body_displacement"][1] == 0.0
    difference = np.max(np.abs(jacobi.plant["body_displacement"] - gs.plant["body_displacement"]))
    assert difference > 1e-5, f"the delay should change the response measurably, got {difference:e} m"


# --- other sample times: only `sample_time` set on the controller FMU ------------------------


@pytest.mark.parametrize("h", [0.0005, 0.002])
@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_sample_time_alone_gives_the_native_controller_for_it(runs, project_root, controller, h):
    """The FMU derives its gains for sample_time as the library's ControllerKind::build does
    (ADRC: Han's rule for the ESO gains; PID: the continuous gains scaled to h), so the
    co-simulation with H = h is the native loop at h, sample by sample."""
    cosim = runs(controller, "step", h=h)
    native = native_trace(project_root, controller, "step", h)
    assert len(cosim.time) == len(native["time"]) == round(1.0 / h) + 1
    np.testing.assert_allclose(cosim.time, native["time"], rtol=0, atol=1e-12)
    worst = np.max(np.abs(cosim.plant["body_displacement"] - native["body_displacement"]))
    assert worst <= 1e-12, f"{worst:e} m"
    scale = np.max(np.abs(native["voltage"]))
    assert np.max(np.abs(cosim.voltage - native["voltage"])) <= 1e-12 * scale


@pytest.mark.parametrize("h", [0.0005, 0.002])
@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_step_is_tracked_at_other_sample_times_as_at_1_ms(runs, controller, h):
    """The same tolerances as tests/sample_time.rs, which records what they were chosen from
    (e.g. ADRC overshoot 0.40 / 0.42 / 0.67 mm at 0.5 / 1 / 2 ms, PID 4.32 / 4.39 / 4.54 mm)."""
    reference, run = runs(controller, "step"), runs(controller, "step", h=h)
    m, ref = metrics(run), metrics(reference)
    final = run.plant["body_displacement"][-1]
    assert abs(final - 0.02) <= 0.01 * 0.02, f"x(1 s) = {final} m"
    assert abs(m["overshoot"] - ref["overshoot"]) <= 0.3e-3, (m["overshoot"], ref["overshoot"])
    assert m["settling_time_2"] is not None and abs(m["settling_time_2"] - ref["settling_time_2"]) <= 0.030
    assert m["settling_time_5"] is not None and abs(m["settling_time_5"] - ref["settling_time_5"]) <= 0.05 * ref["settling_time_5"]
    # Still the paper's comparison: the ADRC's overshoot is at most a fifth of the PID's.
    if controller == "ADRC":
        assert m["overshoot"] <= 0.2 * metrics(runs("PID", "step", h=h))["overshoot"]
