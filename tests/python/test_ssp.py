"""The closed loop as SSP 1.0 packages (`target/fmu/ClosedLoop.ssp` with the ADRC,
`ClosedLoopPid.ssp` with the PID), written by `cargo xtask package` (tools/src/ssp.rs)."""
import zipfile

import pytest
from fmpy.ssp.ssd import read_ssd

PACKAGES = {"ADRC": "ClosedLoop.ssp", "PID": "ClosedLoopPid.ssp"}
CONTROLLER_FMU = {"ADRC": "AdrcController", "PID": "PidController"}


@pytest.fixture(scope="session")
def ssp_path(fmu_dir):
    def path(controller):
        p = fmu_dir / PACKAGES[controller]
        if not p.is_file():
            pytest.fail(f"{p} not found: run `cargo xtask package` first")
        return p

    return path


@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_the_package_validates_against_the_ssp_schema_and_wires_the_loop(ssp_path, controller):
    ssd = read_ssd(str(ssp_path(controller)), validate=True)  # fmpy's bundled SSP 1.0 XSD; raises if invalid
    assert ssd.version == "1.0" and ssd.name == PACKAGES[controller][:-4]
    components = {c.name: c for c in ssd.system.elements}
    assert set(components) == {"road", "controller", "plant"}
    for c in components.values():
        assert c.type == "application/x-fmu-sharedlibrary"
        assert c.name.isidentifier()
    assert components["controller"].source == f"resources/{CONTROLLER_FMU[controller]}.fmu"
    wiring = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    assert wiring == {
        ("road", "road_height", "plant", "road_height"),
        ("plant", "body_displacement", "controller", "measured_displacement"),
        ("controller", "voltage", "plant", "voltage"),
    }
    with zipfile.ZipFile(ssp_path(controller)) as z:
        names = set(z.namelist())
        ssd_text = z.read("SystemStructure.ssd").decode()
    assert {f"resources/{n}.fmu" for n in ("RoadProfile", CONTROLLER_FMU[controller], "VcmQuarterCar")} <= names
    # libcosim's and OMSimulator's fixed-step annotations, and a default experiment.
    assert 'type="com.opensimulationplatform"' in ssd_text and 'baseStepSize="0.001"' in ssd_text
    assert 'type="org.openmodelica"' in ssd_text and 'stepSize="0.001"' in ssd_text
    assert '<ssd:DefaultExperiment startTime="0" stopTime="1">' in ssd_text
    # Every connector is typed (libcosim and ecos need it).
    assert ssd_text.count("<ssd:Connector ") == ssd_text.count("<ssc:Real/>") + ssd_text.count("<ssc:Integer/>")


@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_the_fmi3_package_is_the_same_system_of_the_fmi3_fmus(ssp_path, fmu_dir, controller):
    """`target/fmu/fmi3/ClosedLoop*.ssp`: valid, the same SSD byte for byte (the interface is the
    same in both standards), and its resources are the FMI 3.0 FMUs as packaged (clock-free:
    OMSimulator 3.0 runs it as it is; see COMPATIBILITY.md)."""
    path = fmu_dir / "fmi3" / PACKAGES[controller]
    read_ssd(str(path), validate=True)
    with zipfile.ZipFile(path) as z3, zipfile.ZipFile(ssp_path(controller)) as z2:
        assert z3.read("SystemStructure.ssd") == z2.read("SystemStructure.ssd")
        for n in ("RoadProfile", CONTROLLER_FMU[controller], "VcmQuarterCar"):
            packaged = (fmu_dir / "fmi3" / f"{n}.fmu").read_bytes()
            assert z3.read(f"resources/{n}.fmu") == packaged, n
            with zipfile.ZipFile(fmu_dir / "fmi3" / f"{n}.fmu") as fmu:
                description = fmu.read("modelDescription.xml").decode()
            assert 'fmiVersion="3.0"' in description and "<Clock" not in description


# --- the packages run unchanged in three SSP engines ----------------------------------------
#
# All three are Jacobi masters: each communication step they step every FMU from the inputs of
# the previous exchange and then copy the connections, so the plant sees the command of the
# previous sample. Each must give cosim.py's jacobi trace of the scenario bound in the package.

import numpy as np  # noqa: E402

from cosim import SAMPLE_TIME, SCENARIOS, run_closed_loop  # noqa: E402

TOLERANCE = 1e-9  # m, body displacement


@pytest.fixture(scope="module")
def jacobi(fmu_dir):
    cache = {}

    def trace(controller):
        if controller not in cache:
            cache[controller] = run_closed_loop(fmu_dir, controller, SCENARIOS["step"], master="jacobi")
        return cache[controller]

    return trace


def bound_parameters(ssp):
    """The package's parameter values, as {component: {variable: (type, value)}}."""
    out = {}
    for c in read_ssd(str(ssp)).system.elements:
        for binding in c.parameterBindings:
            for pset in binding.parameterValues:
                assert pset.name == "step"
                for p in pset.parameters:
                    out.setdefault(c.name, {})[p.name] = (p.type, p.value)
    return out


def test_the_bound_scenario_is_the_step_scenario(ssp_path):
    for controller in PACKAGES:
        bound = bound_parameters(ssp_path(controller))
        assert float(bound["controller"]["reference"][1]) == SCENARIOS["step"].setpoint
        assert int(bound["road"]["profile"][1]) == SCENARIOS["step"].road_profile
        assert float(bound["controller"]["sample_time"][1]) == SAMPLE_TIME


def check(x_engine, k, reference, gauss_seidel_reference=None):
    assert len(k) >= round(SCENARIOS["step"].duration / SAMPLE_TIME), f"only {len(k)} samples"
    worst = np.max(np.abs(x_engine - reference[k]))
    assert worst <= TOLERANCE, f"{worst:e} m"
    return worst


@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_fmpy_ssp_runs_the_package_as_the_jacobi_master(ssp_path, jacobi, controller):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    ssp = ssp_path(controller)
    # fmpy.ssp applies no parameter binding of the SSD by itself: pass them, prefixed by the
    # component name, as it expects.
    pset = ParameterSet(name="step")
    for component, values in bound_parameters(ssp).items():
        for name, (kind, value) in values.items():
            p = Parameter(name=f"{component}.{name}")
            p.type, p.value = kind, value
            pset.parameters.append(p)
    result = simulate_ssp(str(ssp), stop_time=SCENARIOS["step"].duration, step_size=SAMPLE_TIME, parameter_set=pset)
    # Its row at t holds the outputs after the step from t, i.e. at t + h.
    k = np.rint(result["time"] / SAMPLE_TIME).astype(int) + 1
    keep = k < len(jacobi(controller).time)
    check(result["plant.body_displacement"][keep], k[keep], jacobi(controller).plant["body_displacement"])


@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_libcosim_loads_the_package_and_runs_it_as_the_jacobi_master(ssp_path, jacobi, controller):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    # No step size given: libcosim takes it from the package's com.opensimulationplatform annotation.
    ex = CosimExecution.from_ssp_file(ssp_path=str(ssp_path(controller)))
    slaves = {s.name.decode(): s.index for s in ex.slave_infos()}
    assert set(slaves) == {"road", "controller", "plant"}
    plant = slaves["plant"]
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(plant)}["body_displacement"]
    series = CosimObserver.create_time_series()
    ex.add_observer(series)
    series.start_time_series(plant, value_reference=vr, variable_type=CosimVariableType.REAL)
    samples = round(SCENARIOS["step"].duration / SAMPLE_TIME)
    assert ex.simulate_until(target_time=round(SCENARIOS["step"].duration * 1e9))
    times, _, values = series.time_series_real_samples(plant, vr, from_step=0, sample_count=samples + 1)
    k = np.rint(np.array(times) * 1e-9 / SAMPLE_TIME).astype(int)
    assert np.all(np.diff(k) == 1), "libcosim did not step at the annotated 1 ms"
    check(np.array(values), k, jacobi(controller).plant["body_displacement"])


@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_ecos_loads_the_package_and_runs_it_as_the_jacobi_master(ssp_path, jacobi, controller, fmu_dir):
    # ecospy's native library needs libtbb.so.12 (Debian: libtbb12); without it this import fails
    # with "OSError: libtbb.so.12: cannot open shared object file", reported as the failure.
    from ecospy import EcosLib, EcosSimulation

    EcosLib.set_log_level("warn")
    samples = round(SCENARIOS["step"].duration / SAMPLE_TIME)
    x = []
    with EcosSimulation(ssp_path=str(ssp_path(controller)), step_size=SAMPLE_TIME) as sim:
        sim.init(parameter_set="step")  # ecos collects the components' sets by name
        x.append(sim.get_real("plant::body_displacement"))
        for _ in range(samples):
            sim.step()
            x.append(sim.get_real("plant::body_displacement"))
        sim.terminate()
    reference = jacobi(controller).plant["body_displacement"]
    check(np.array(x), np.arange(samples + 1), reference)
    # ... and it is really the delayed loop, not the zero-delay one.
    gauss_seidel = run_closed_loop(fmu_dir, controller, SCENARIOS["step"]).plant["body_displacement"]
    assert np.max(np.abs(np.array(x) - gauss_seidel)) > 1e-6
