"""Static and tool-level compliance of the packaged FMUs: validators, exported symbols, the C
signatures, the checked-in model descriptions, and a default fmpy simulation of each FMU.

Every test here reads the .fmu files in `fmu_dir` (conftest), i.e. what an importer gets.
"""
import math
import re
import shutil
import subprocess
import tomllib
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import WORKSPACE_FMUS, assert_fmutool_compliant

FMUS = ("AdrcController", "PidController", "VcmQuarterCar", "RoadProfile")

# Every function of the FMI 2.0 common and co-simulation API (FMI 2.0.4 §2.1, §4.2). FMI 2.0.4
# §2.3: a co-simulation FMU must export all of them, even the unsupported ones.
FMI2_CS_FUNCTIONS = (
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
)
assert len(set(FMI2_CS_FUNCTIONS)) == 34

# The Model Exchange functions (FMI 2.0.4 §3.2): an FMU offering both interfaces exports both sets.
FMI2_ME_FUNCTIONS = (
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
)
FMI2_FUNCTIONS = FMI2_CS_FUNCTIONS + FMI2_ME_FUNCTIONS
assert len(set(FMI2_FUNCTIONS)) == 44
# Every FMI 3.0 function, from the standard's own header (fmpy's copy): an FMI 3.0 FMU exports
# them all. The binaries carry both standards' functions.
FMI3_FUNCTIONS = tuple(sorted(set(re.findall(r"\b(fmi3\w+)TYPE\b",
                                             (Path(fmpy.__file__).parent / "c-code" / "fmi3FunctionTypes.h").read_text()))))
assert len(FMI3_FUNCTIONS) == 75

# Table 1 of the paper (the plant's defaults).
KF, RA, KS = 8.2, 5.9, 420.0


def fmu_path(fmu_dir: Path, name: str) -> Path:
    return fmu_dir / f"{name}.fmu"


def output_names(path: Path) -> list[str]:
    md = read_model_description(str(path))
    return [v.name for v in md.modelVariables if v.causality == "output"]


def dynamic_symbols(so: Path) -> set[str]:
    nm = shutil.which("nm")
    assert nm, "nm (binutils) is needed to read the FMU binaries' exports"
    out = subprocess.run([nm, "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    # Lines: "<address> <type> <name>"; only text (code) symbols are functions.
    return {parts[2] for parts in (line.split() for line in out.splitlines()) if len(parts) == 3 and parts[1] in "Tt"}


# --- validators ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", WORKSPACE_FMUS)
def test_fmpy_validate_finds_no_problems(fmu_dir, name):
    problems = validate_fmu(str(fmu_path(fmu_dir, name)))
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("name", WORKSPACE_FMUS)
def test_fmutool_check_passes(fmu_dir, name):
    assert_fmutool_compliant(fmu_path(fmu_dir, name), "2.0")


# --- the archive -----------------------------------------------------------------------------


@pytest.mark.parametrize("name", WORKSPACE_FMUS)
def test_archive_layout(fmu_dir, name):
    """The entries an importer looks for, with forward slashes and no absolute/relative escapes."""
    with zipfile.ZipFile(fmu_path(fmu_dir, name)) as z:
        names = z.namelist()
        assert z.testzip() is None
    assert "modelDescription.xml" in names
    assert f"binaries/linux64/{name}.so" in names
    for entry in names:
        assert "\\" not in entry and not entry.startswith(("/", ".")), entry


CRATE_DIRS = {
    "AdrcController": "adrc_controller",
    "PidController": "pid_controller",
    "VcmQuarterCar": "vcm_quarter_car",
    "RoadProfile": "road_profile",
}


@pytest.mark.parametrize("name", FMUS)
def test_documentation_and_licence_are_packaged(fmu_dir, project_root, name):
    with zipfile.ZipFile(fmu_path(fmu_dir, name)) as z:
        index = z.read("documentation/index.html").decode("utf-8")
        licence = z.read("documentation/licenses/LICENSE").decode("utf-8")
    crate = project_root / "fmu" / CRATE_DIRS[name]
    fragment = (crate / "documentation.html").read_text(encoding="utf-8")
    assert fragment.strip() and fragment.strip() in index
    # The fragments it shares with other FMUs (the controllers' sampled loop), each in full.
    with open(crate / "Cargo.toml", "rb") as f:
        shared = tomllib.load(f)["package"]["metadata"]["fmu"].get("shared-documentation", [])
    for path in shared:
        assert (crate / path).read_text(encoding="utf-8").strip() in index, path
    assert index.lstrip().lower().startswith("<!doctype html")
    assert "Actuators" in fragment and "2022, 11, 351" in fragment
    # The generated variables table lists every variable.
    md = read_model_description(str(fmu_path(fmu_dir, name)))
    for v in md.modelVariables:
        assert v.name in index, v.name
    assert licence == (project_root / "LICENSE").read_text(encoding="utf-8")


@pytest.mark.parametrize("name", WORKSPACE_FMUS)
def test_model_description_in_fmu_is_the_checked_in_one(fmu_dir, project_root, name):
    with zipfile.ZipFile(fmu_path(fmu_dir, name)) as z:
        packaged = z.read("modelDescription.xml")
    checked_in = (project_root / "modelDescription" / f"{name}.xml").read_bytes()
    assert packaged == checked_in, f"modelDescription.xml in {name}.fmu differs from modelDescription/{name}.xml"


@pytest.mark.parametrize("name", FMUS)
def test_model_description_identifies_this_fmu(fmu_dir, name):
    md = read_model_description(str(fmu_path(fmu_dir, name)))
    assert md.fmiVersion == "2.0"
    assert md.modelName == name
    assert md.coSimulation is not None and md.modelExchange is not None
    assert md.coSimulation.modelIdentifier == name and md.modelExchange.modelIdentifier == name
    assert md.modelExchange.canGetAndSetFMUstate and md.modelExchange.canSerializeFMUstate
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert not md.coSimulation.canBeInstantiatedOnlyOncePerProcess
    # FMU state is implemented for every FMU (tests/python/test_fmu_state.py exercises it).
    assert md.coSimulation.canGetAndSetFMUstate
    assert md.coSimulation.canSerializeFMUstate
    assert re.fullmatch(r"\{[0-9a-f]{8}(-[0-9a-f]{4}){3}-[0-9a-f]{12}\}", md.guid), md.guid
    assert md.defaultExperiment is not None and md.defaultExperiment.stopTime == "1"


def test_guids_differ_between_fmus(fmu_dir):
    guids = {read_model_description(str(fmu_path(fmu_dir, n))).guid for n in FMUS}
    assert len(guids) == len(FMUS)


# --- the binaries ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", WORKSPACE_FMUS)
def test_binary_exports_every_fmi2_function(fmu_dir, tmp_path, name):
    with zipfile.ZipFile(fmu_path(fmu_dir, name)) as z:
        so = Path(z.extract(f"binaries/linux64/{name}.so", tmp_path))
    exported = dynamic_symbols(so)
    missing = [f for f in FMI2_FUNCTIONS if f not in exported]
    assert missing == [], f"{name}.so does not export {missing}"
    # No other fmi2* names (a typo'd or FMI 3 symbol would show here).
    extra = sorted(s for s in exported if s.startswith("fmi2") and s not in FMI2_FUNCTIONS)
    assert extra == [], f"{name}.so exports unexpected fmi2 symbols {extra}"


def test_header_declares_exactly_the_fmi2_functions(project_root):
    header = (project_root / "fmu" / "export" / "include" / "fmi_export.h").read_text()
    declared = set(re.findall(r"\b(fmi2[A-Za-z]+)\(", header))
    assert declared == set(FMI2_FUNCTIONS)


def test_c_signatures_match_the_official_headers(project_root):
    gcc = shutil.which("gcc")
    assert gcc, "gcc is needed for the C signature check"
    c_code = Path(fmpy.__file__).parent / "c-code"
    assert (c_code / "fmi2Functions.h").is_file()
    cmd = [
        gcc,
        "-std=c99",
        "-Wall",
        "-Werror",
        "-fsyntax-only",
        "-I",
        str(c_code),
        "-I",
        "fmu/export/include",
        "fmu/export/tests/c/check_signatures.c",
    ]
    proc = subprocess.run(cmd, cwd=project_root, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stderr}"


def test_c_signature_check_covers_every_function(project_root):
    """The check program assigns each exported function to its official fmi2XxxTYPE pointer."""
    source = (project_root / "fmu" / "export" / "tests" / "c" / "check_signatures.c").read_text()
    for f in FMI2_FUNCTIONS:
        assert re.search(rf"\b{f}TYPE\s*\*\s*\w+\s*=\s*{f}\s*;", source), f


# --- fmpy.simulate_fmu with the default parameters -------------------------------------------


@pytest.mark.parametrize("name", FMUS)
def test_simulate_model_exchange_with_the_default_experiment(fmu_dir, name):
    """fmpy's own Model Exchange driver (its CVode, the DefaultExperiment's stop time and step)
    runs every FMU; with no inputs the outputs are those of the Co-Simulation run."""
    path = fmu_path(fmu_dir, name)
    experiment = read_model_description(str(path)).defaultExperiment
    me = simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", validate=True)
    cs = simulate_fmu(str(path), fmi_type="CoSimulation", validate=True)
    expected = ["time"] + output_names(path)
    assert list(me.dtype.names) == expected
    assert me["time"][-1] == pytest.approx(float(experiment.stopTime), abs=1e-12)
    for column in expected[1:]:
        assert np.all(np.isfinite(me[column])), column
        # Compare where both recorded (ME adds rows at events); the road's bump to 1e-12 m.
        at = np.isin(cs["time"], me["time"])
        me_at = np.array([me[column][np.nonzero(me["time"] == t)[0][-1]] for t in cs["time"][at]])
        np.testing.assert_allclose(me_at, cs[column][at], rtol=0, atol=1e-12, err_msg=column)
    if name == "RoadProfile":
        assert me["road_height"].max() == pytest.approx(0.02, abs=1e-5)  # the 20 mm bump


@pytest.mark.parametrize("name", FMUS)
def test_simulate_with_defaults(fmu_dir, name):
    path = fmu_path(fmu_dir, name)
    result = simulate_fmu(
        str(path), fmi_type="CoSimulation", stop_time=1.0, output_interval=0.001, validate=True
    )
    expected = ["time"] + output_names(path)
    assert list(result.dtype.names) == expected
    assert len(result) == 1001
    assert result["time"][0] == 0.0 and result["time"][-1] == pytest.approx(1.0, abs=1e-12)
    for column in expected:
        assert np.all(np.isfinite(result[column])), column
    if name in ("AdrcController", "PidController", "VcmQuarterCar"):
        # Zero inputs from rest: everything stays at rest.
        for column in expected[1:]:
            assert np.all(result[column] == 0.0), column


def test_road_profile_bump_peak(fmu_dir):
    result = simulate_fmu(
        str(fmu_path(fmu_dir, "RoadProfile")), fmi_type="CoSimulation", stop_time=1.0, output_interval=0.001
    )
    t, xr = result["time"], result["road_height"]
    # xr = 0.02 sin(10 (t - 0.1)) for 0.1 <= t < 0.1 + pi/10, else 0.
    expected = np.where((t >= 0.1) & (t < 0.1 + math.pi / 10), 0.02 * np.sin(10 * (t - 0.1)), 0.0)
    np.testing.assert_allclose(xr, expected, rtol=0, atol=1e-9)
    peak = int(np.argmax(xr))
    assert xr[peak] == pytest.approx(0.02, abs=1e-6)
    assert t[peak] == pytest.approx(0.1 + math.pi / 20, abs=0.0006)
    assert np.all(xr[t < 0.1 - 1e-9] == 0.0) and np.all(xr[t > 0.1 + math.pi / 10 + 1e-9] == 0.0)


def test_road_profile_other_profiles(fmu_dir):
    path = str(fmu_path(fmu_dir, "RoadProfile"))
    flat = simulate_fmu(path, fmi_type="CoSimulation", stop_time=1.0, output_interval=0.01, start_values={"profile": 0})
    assert np.all(flat["road_height"] == 0.0)
    cam = simulate_fmu(path, fmi_type="CoSimulation", stop_time=1.2, output_interval=0.001, start_values={"profile": 2})
    t = cam["time"]
    # Assumed eccentric cam: lift/2 (1 - cos(2 pi n/60 t)), lift 10 mm, n = 50 rpm.
    np.testing.assert_allclose(cam["road_height"], 0.005 * (1 - np.cos(2 * np.pi * 50 / 60 * t)), rtol=0, atol=1e-9)
    iso = simulate_fmu(path, fmi_type="CoSimulation", stop_time=2.0, output_interval=0.001, start_values={"profile": 3})
    xr = iso["road_height"]
    assert xr[0] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.isfinite(xr)) and np.std(xr) > 1e-5 and np.max(np.abs(xr)) < 0.5
    # Same seed, same road; another seed, another road.
    again = simulate_fmu(path, fmi_type="CoSimulation", stop_time=2.0, output_interval=0.001, start_values={"profile": 3})
    np.testing.assert_array_equal(again["road_height"], xr)
    other = simulate_fmu(
        path, fmi_type="CoSimulation", stop_time=2.0, output_interval=0.001, start_values={"profile": 3, "seed": 7}
    )
    assert np.max(np.abs(other["road_height"] - xr)) > 1e-5


def test_quarter_car_constant_voltage_settles_to_static_deflection(fmu_dir):
    """A constant coil voltage V gives the static current V/Ra and force kF V/Ra, which the
    suspension spring alone carries: x -> kF V/(Ra Ks). fmpy cuts the communication steps at the
    input's time points, so the steps are not all 0.01 s (variable step sizes)."""
    volts = 2.0
    # The voltage steps up at 5.005 s (a repeated time point is an input event), off the 0.01 s grid.
    inp = np.array(
        [(0.0, 0.0), (5.005, 0.0), (5.005, volts), (10.0, volts)], dtype=[("time", np.float64), ("voltage", np.float64)]
    )
    steps = []

    def log_call(message):
        match = re.match(r"fmi2DoStep\(.*communicationStepSize=([^,]+),", message)
        if match:
            steps.append(float(match.group(1)))

    result = simulate_fmu(
        str(fmu_path(fmu_dir, "VcmQuarterCar")),
        fmi_type="CoSimulation",
        stop_time=10.0,
        output_interval=0.01,
        input=inp,
        fmi_call_logger=log_call,
    )
    assert len(steps) > 900 and min(steps) < 0.0099 and max(steps) > 0.0099, sorted(set(round(h, 6) for h in steps))
    expected = KF * volts / (RA * KS)
    assert expected == pytest.approx(6.618e-3, rel=1e-3)
    assert result["body_displacement"][-1] == pytest.approx(expected, rel=1e-4)
    # The tyre carries nothing extra: the motor force and the spring cancel on the wheel.
    assert abs(result["wheel_displacement"][-1]) < 1e-6 * expected
    assert result["coil_current"][-1] == pytest.approx(volts / RA, rel=1e-6)
    assert result["actuator_force"][-1] == pytest.approx(KF * volts / RA, rel=1e-6)
    assert abs(result["body_velocity"][-1]) < 1e-6
    # The same through start_values, with the default interval of fmpy's 500 steps.
    held = simulate_fmu(
        str(fmu_path(fmu_dir, "VcmQuarterCar")), fmi_type="CoSimulation", stop_time=10.0, start_values={"voltage": volts}
    )
    assert held["body_displacement"][-1] == pytest.approx(expected, rel=1e-4)
