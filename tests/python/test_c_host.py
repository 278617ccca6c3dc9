"""A plain C host (tests/c/closed_loop.c, compiled here with gcc against fmpy's FMI 2.0 headers)
runs the whole closed loop from the packaged binaries, with the three FMU states saved,
serialized, deserialized and restored half way: natively it must reproduce the fmpy master,
and under valgrind memcheck it must show no memory error and no leak."""
import shutil
import subprocess
from pathlib import Path

import fmpy
import pytest
from fmpy import extract, read_model_description

from cosim import SCENARIOS, metrics, run_closed_loop

HEADERS = Path(fmpy.__file__).parent / "c-code"
FMUS = ("RoadProfile", "AdrcController", "PidController", "VcmQuarterCar")
# The value references closed_loop.c hard-codes, by FMU.
EXPECTED_VRS = {
    "RoadProfile": {"road_height": 0},
    "AdrcController": {"reference": 0, "measured_displacement": 1, "voltage": 2},
    "PidController": {"reference": 0, "measured_displacement": 1, "voltage": 2},
    "VcmQuarterCar": {"voltage": 0, "road_height": 1, "body_displacement": 2},
}


@pytest.fixture(scope="module")
def host(project_root, tmp_path_factory):
    out = tmp_path_factory.mktemp("c-host") / "closed_loop"
    subprocess.run(
        ["gcc", "-std=c99", "-O1", "-g", "-Wall", "-Wextra", "-Werror", f"-I{HEADERS}",
         str(project_root / "tests/c/closed_loop.c"), "-o", str(out), "-ldl", "-lm"],
        check=True,
    )
    return out


@pytest.fixture(scope="module")
def fmus(fmu_dir, tmp_path_factory):
    unzipped = {}
    for name in FMUS:
        path = str(Path(fmu_dir) / f"{name}.fmu")
        md = read_model_description(path)
        vrs = {v.name: v.valueReference for v in md.modelVariables}
        assert {k: vrs[k] for k in EXPECTED_VRS[name]} == EXPECTED_VRS[name], name
        unzipped[name] = (extract(path, unzipdir=str(tmp_path_factory.mktemp(name))), md.guid)
    return unzipped


def command(host, fmus, controller):
    (road, g_road), (ctrl, g_ctrl), (plant, g_plant) = fmus["RoadProfile"], fmus[controller], fmus["VcmQuarterCar"]
    return [str(host), road, ctrl, plant, controller, g_road, g_ctrl, g_plant]


@pytest.mark.parametrize("controller, label", [("AdrcController", "ADRC"), ("PidController", "PID")])
def test_c_host_runs_and_restores_the_loop_like_fmpy(host, fmus, fmu_dir, controller, label):
    run = subprocess.run(command(host, fmus, controller), capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    peak = float(run.stdout.split()[-1])
    expected = metrics(run_closed_loop(Path(fmu_dir), label, SCENARIOS["bump"]))["peak_body_displacement"]
    assert peak == pytest.approx(expected, rel=1e-12, abs=0)


@pytest.mark.parametrize("controller", ["AdrcController", "PidController"])
def test_the_closed_loop_with_fmu_states_is_clean_under_valgrind_memcheck(host, fmus, controller):
    valgrind = shutil.which("valgrind")
    assert valgrind, "valgrind is required (cargo xtask setup installs it)"
    run = subprocess.run(
        [valgrind, "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite,indirect",
         "--show-leak-kinds=definite,indirect", *command(host, fmus, controller)],
        capture_output=True, text=True,
    )
    assert run.returncode == 0, run.stderr[-4000:]
    assert "ERROR SUMMARY: 0 errors" in run.stderr, run.stderr[-4000:]
