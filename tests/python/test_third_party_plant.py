"""A plant and a controller nobody on this project wrote, swapped in for ours. The plant: an independent numpy
implementation of the quarter car + VCM (tools/third_party/quarter_car_plant.py, no import of
our code) exported with pythonfmu 0.7.0, closed with our AdrcController.fmu (and PidController)
through fmpy: cosim.py's master with the plant path swapped, and the SSP package with the plant
FMU replaced, run by fmpy.ssp. Both agree with our plant's loop to 1e-6 m.

What the swap needs: the plant's variable names (inputs `voltage` [V], `road_height` [m];
outputs as VcmQuarterCar's, body displacement upward positive from static equilibrium), inputs
held over the step (zero-order hold), a communication step equal to the controller's
`sample_time`, and the same master order. pythonfmu's binary has no libpython NEEDED entry:
inside a Python host (fmpy, libcosimpy, ecospy) the interpreter's symbols resolve it and the
class runs in the host's interpreter, so numpy must be importable there; in a non-Python host
(the ecos CLI, a C master) it needs LD_PRELOAD=<prefix>/lib/libpython3.X.so.1.0.

The converse: an independent pythonfmu PID (tools/third_party/pid_controller.py, the paper's
formula, one sample per communication step) drives our VcmQuarterCar.fmu and agrees with our
PidController.fmu's loop to 1e-6 m.
"""
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from cosim import SCENARIOS, run_closed_loop

TOLERANCE = 1e-6  # m, body displacement


def build_with_pythonfmu(project_root, tmp_path_factory, script, name):
    out = tmp_path_factory.mktemp("pythonfmu")
    pythonfmu = shutil.which("pythonfmu", path=str(sys.prefix + "/bin")) or "pythonfmu"
    subprocess.run([pythonfmu, "build", "-f", str(project_root / script), "--no-external-tool", "-d", str(out)],
                   check=True, capture_output=True)
    fmu = out / f"{name}.fmu"
    with zipfile.ZipFile(fmu) as z:
        assert 'generationTool="PythonFMU 0.7.0"' in z.read("modelDescription.xml").decode()
    return fmu


@pytest.fixture(scope="session")
def third_party_plant(project_root, tmp_path_factory):
    return build_with_pythonfmu(project_root, tmp_path_factory, "tools/third_party/quarter_car_plant.py",
                                "QuarterCarPlant")


@pytest.fixture(scope="session")
def third_party_pid(project_root, tmp_path_factory):
    return build_with_pythonfmu(project_root, tmp_path_factory, "tools/third_party/pid_controller.py", "ThirdPartyPid")


@pytest.mark.parametrize("scenario", ["step", "bump"])
def test_a_third_party_pid_drives_our_plant_like_ours(fmu_dir, third_party_pid, scenario):
    theirs = run_closed_loop(fmu_dir, "PID", SCENARIOS[scenario], controller_path=third_party_pid)
    ours = run_closed_loop(fmu_dir, "PID", SCENARIOS[scenario])
    for name in ("body_displacement", "suspension_deflection"):
        worst = np.max(np.abs(theirs.plant[name] - ours.plant[name]))
        assert worst <= TOLERANCE, f"{name}: {worst:e} m"
    assert np.max(np.abs(ours.voltage)) > 1.0  # the PID is acting, not two zeros


@pytest.mark.parametrize("scenario", ["step", "bump"])
@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_the_third_party_plant_closes_the_loop_like_ours(fmu_dir, third_party_plant, controller, scenario):
    theirs = run_closed_loop(fmu_dir, controller, SCENARIOS[scenario], plant_path=third_party_plant)
    ours = run_closed_loop(fmu_dir, controller, SCENARIOS[scenario])
    for name in ("body_displacement", "suspension_deflection", "tire_deflection"):
        worst = np.max(np.abs(theirs.plant[name] - ours.plant[name]))
        assert worst <= TOLERANCE, f"{name}: {worst:e} m"
    assert np.max(np.abs(ours.plant["suspension_deflection"])) > 1e-3  # a real response, not two zeros


def test_the_ssp_package_runs_with_the_plant_replaced(fmu_dir, third_party_plant, tmp_path):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    swapped = tmp_path / "ClosedLoopThirdPartyPlant.ssp"
    with zipfile.ZipFile(fmu_dir / "ClosedLoop.ssp") as src, zipfile.ZipFile(swapped, "w") as dst:
        for item in src.namelist():
            if item == "resources/VcmQuarterCar.fmu":
                continue
            data = src.read(item)
            if item == "SystemStructure.ssd":
                data = data.replace(b'source="resources/VcmQuarterCar.fmu"', b'source="resources/QuarterCarPlant.fmu"')
            dst.writestr(item, data)
        dst.write(third_party_plant, "resources/QuarterCarPlant.fmu")
    pset = ParameterSet(name="step")
    for name, kind, value in (("road.profile", "Integer", "0"), ("controller.reference", "Real", "0.02")):
        p = Parameter(name=name)
        p.type, p.value = kind, value
        pset.parameters.append(p)
    result = simulate_ssp(str(swapped), stop_time=1.0, step_size=0.001, parameter_set=pset)
    ours = run_closed_loop(fmu_dir, "ADRC", SCENARIOS["step"], master="jacobi").plant["body_displacement"]
    x = result["plant.body_displacement"][:-1]
    worst = np.max(np.abs(x - ours[1 : len(x) + 1]))
    assert worst <= TOLERANCE, f"{worst:e} m"


def test_sampled_cases_of_the_default_study_rerun_on_the_independent_plant(fmu_dir, third_party_plant, tmp_path):
    """The default study's first sample (its 12 cases: step, bump and the ISO road, unsaturated
    and at 24 V, ADRC and PID, with that sample's body mass, spring, damper and coil resistance
    and road) through the sweep on our plant (the fmu engine, the Rust master) and again on the
    independent numpy plant (the fmpy engine: pythonfmu runs in a Python host), its parameters
    under their own names and drawn from the same seed: every metric within 1e-6."""
    import sweep
    text = (sweep.PROJECT_ROOT / "studies/robustness.toml").read_text().replace("samples = 100\n", "samples = 1\n")
    ours_path = tmp_path / "ours.toml"
    ours_path.write_text(text)
    renamed = {"plant.body_mass": "plant.mb", "plant.spring_stiffness": "plant.Ks", "plant.damping": "plant.Cs",
               "plant.coil_resistance": "plant.Ra"}
    for old, new in renamed.items():
        assert f'"{old}"' in text
        text = text.replace(f'"{old}"', f'"{new}"')
    theirs_path = tmp_path / "theirs.toml"
    theirs_path.write_text(text.replace("[set]", f'[fmus]\nplant = "{third_party_plant}"\n\n[set]'))
    sweep.run_study(sweep.load_study(ours_path, fmu_dir), tmp_path / "ours", engine="fmu", workers=0, progress=False)
    sweep.run_study(sweep.load_study(theirs_path, fmu_dir), tmp_path / "theirs", engine="fmpy", workers=0,
                    progress=False)
    ours = {r["case"]: r for r in sweep.read_results(tmp_path / "ours" / "results.csv")}
    theirs = {r["case"]: r for r in sweep.read_results(tmp_path / "theirs" / "results.csv")}
    assert len(ours) == len(theirs) == 12
    for case, a in ours.items():
        b = theirs[case]
        assert a["status"] == b["status"] == "ok", (case, b["error"])
        for old, new in renamed.items():
            assert a[old] == b[new]  # the same drawn parameters
        for m in sweep.METRICS:
            if a[m] == "":
                assert b[m] == "", (case, m)
                continue
            x, y = float(a[m]), float(b[m])
            assert abs(x - y) <= 1e-6 * max(abs(x), abs(y), 1e-3), (case, m, x, y)
