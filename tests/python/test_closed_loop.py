"""The FMUs in a scripted fmpy master reproduce the library's native closed loop sample by
sample, and so the paper's relative claims."""
import csv
import os
import subprocess

import numpy as np
import pytest

from cosim import PLANT_OUTPUTS, SCENARIOS, metrics, run_closed_loop


def native_trace(project_root, controller, scenario):
    """The native run from `closed_loop_trace`, as columns."""
    cargo = os.environ.get("CARGO", "cargo")
    out = subprocess.run(
        [cargo, "run", "--quiet", "--release", "--package", "vcm_adrc", "--bin", "closed_loop_trace", "--",
         controller.lower(), scenario],
        cwd=project_root, check=True, capture_output=True, text=True,
    ).stdout
    rows = list(csv.DictReader(out.splitlines()))
    return {key: np.array([float(r[key]) for r in rows]) for key in rows[0]}


@pytest.fixture(scope="module")
def runs(fmu_dir):
    cache = {}

    def run(controller, scenario, master="gauss-seidel"):
        key = (controller, scenario, master)
        if key not in cache:
            cache[key] = run_closed_loop(fmu_dir, controller, SCENARIOS[scenario], master)
        return cache[key]

    return run


@pytest.mark.parametrize("scenario", ["step", "bump", "cam"])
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


def test_paper_claims_hold_in_the_cosimulation(runs):
    step_adrc, step_pid = metrics(runs("ADRC", "step")), metrics(runs("PID", "step"))
    bump_adrc, bump_pid = metrics(runs("ADRC", "bump")), metrics(runs("PID", "bump"))
    assert step_adrc["overshoot"] <= 0.2 * step_pid["overshoot"]
    assert step_adrc["settling_time_2"] <= 0.5 * step_pid["settling_time_2"]
    assert step_adrc["rise_time_50"] > step_pid["rise_time_50"]
    assert bump_adrc["peak_body_displacement"] <= 0.17 * bump_pid["peak_body_displacement"]
    assert 1.10 <= bump_adrc["peak_suspension_deflection"] / bump_pid["peak_suspension_deflection"] <= 1.25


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
