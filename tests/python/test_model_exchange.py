"""The FMUs' Model Exchange interface through fmpy's low-level API (`fmpy.fmi2.FMU2Model`) and
fmpy's CVode, against their co-simulation interface and an independent transcription of
MODEL.md.

- The plant under CVode, driven by a co-simulation loop's voltage and road traces, against the
  exact co-simulation plant (and what each tolerance gives).
- The Model Exchange closed loop of `tools/me_cosim.py` against the co-simulation
  Gauss-Seidel loop of `tools/cosim.py`: sample instants, commands, body displacement, the
  paper's table and claims.
- Directional derivatives against A, B, C, D built here from Table 1 and against central
  finite differences; the co-simulation interface's D.
- The Model Exchange calling sequence and its errors, FMU state in Event and Continuous-Time
  Mode, and the time events the controllers and the road announce.

fmpy's logger proxy is process-wide, so the callbacks, the message list and the error
helpers are test_fmu_api's.
"""
import ctypes
import functools
import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2OK, fmi2Real
from test_fmu_api import CALLBACKS, FMUS, H, MESSAGES, clear_messages, errors, expect_error  # noqa: F401
from test_fmu_api import initialise, stop
from test_closed_loop import assert_paper_claims

import cosim
import me_cosim
from cosim import PLANT_OUTPUTS, SCENARIOS, metrics

STATES = ("body_displacement", "body_velocity", "wheel_displacement", "wheel_velocity", "coil_current")
DERIVATIVES = ("body_velocity", "body_acceleration", "wheel_velocity", "wheel_acceleration", "coil_current_rate")
INPUTS = ("voltage", "road_height")
# measured_displacement is x as the sensor reads it; with the default (ideal) sensor, x.
OUTPUTS = PLANT_OUTPUTS + ("wheel_acceleration", "measured_displacement")
BUMP_END = 0.1 + math.pi / 10


# --- fixtures: unzipped FMUs and cached runs --------------------------------------------------


class Unzipped:
    def __init__(self, name, fmu_dir, tmp):
        path = Path(fmu_dir) / f"{name}.fmu"
        self.name = name
        self.directory = extract(str(path), unzipdir=str(tmp))
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    def _open(self, cls, interface, instance_name):
        return cls(
            guid=self.md.guid,
            unzipDirectory=self.directory,
            modelIdentifier=interface.modelIdentifier,
            instanceName=instance_name or self.name,
        )

    def model(self, instance_name=None) -> FMU2Model:
        return self._open(FMU2Model, self.md.modelExchange, instance_name)

    def slave(self, instance_name=None) -> FMU2Slave:
        return self._open(FMU2Slave, self.md.coSimulation, instance_name)


@pytest.fixture(scope="module")
def me(fmu_dir, tmp_path_factory):
    return {name: Unzipped(name, fmu_dir, tmp_path_factory.mktemp(f"me-{name}")) for name in FMUS}


def reals(n, values=()):
    return (fmi2Real * n)(*values)


@pytest.fixture(scope="module")
def cs_runs(fmu_dir):
    cache = {}

    def run(controller, scenario):
        if (controller, scenario) not in cache:
            cache[controller, scenario] = cosim.run_closed_loop(fmu_dir, controller, SCENARIOS[scenario])
        return cache[controller, scenario]

    return run


@pytest.fixture(scope="module")
def me_runs(fmu_dir):
    cache = {}

    def run(controller, scenario, road="sampled"):
        key = (controller, scenario, road)
        if key not in cache:
            cache[key] = me_cosim.run_closed_loop(fmu_dir, controller, SCENARIOS[scenario], road=road, callbacks=CALLBACKS)
        return cache[key]

    return run


def worst(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


# --- a. the plant under CVode against the exact co-simulation plant ---------------------------


@pytest.mark.parametrize("controller,scenario", [("ADRC", "step"), ("PID", "bump")])
def test_plant_under_cvode_matches_the_exact_cosimulation_plant(fmu_dir, cs_runs, controller, scenario):
    """The ME plant, its inputs held from one sample to the next (a time event at each) exactly
    as the co-simulation plant holds them over its step, integrated by fmpy's CVode (BDF,
    restarted at every event, absolute tolerance rtol times the FMU's nominals 0.01 m,
    0.1 m/s, 0.01 m, 0.1 m/s, 1 A), against the co-simulation plant's exact matrix-exponential
    step, at every sample of 1 s. Largest errors measured (snapshot of 949411c):

        rtol    ADRC step: body / wheel [m]   PID bump: body / wheel [m]
        1e-6    3.5e-8 / 6.5e-8               3.0e-8 / 1.1e-7
        1e-8    4.8e-10 / 6.5e-10             3.7e-10 / 1.2e-9
        1e-10   5.1e-12 / 6.5e-12             4.3e-12 / 1.2e-11

    The error falls in proportion to rtol; the issue's 1e-8 m holds from rtol 1e-8 on and
    with a margin of 1000 at the default 1e-10."""
    cs = cs_runs(controller, scenario)
    errors_by_rtol = {}
    for rtol in (1e-6, 1e-8, 1e-10):
        plant = me_cosim.drive_plant(fmu_dir, cs.time, cs.voltage, cs.road_height, rtol, callbacks=CALLBACKS)
        errors_by_rtol[rtol] = {n: worst(plant[n], cs.plant[n]) for n in ("body_displacement", "wheel_displacement")}
    for name in ("body_displacement", "wheel_displacement"):
        e = [errors_by_rtol[rtol][name] for rtol in (1e-6, 1e-8, 1e-10)]
        assert e[2] <= 1e-8, f"{name}: {e[2]:e} m at rtol 1e-10"
        # Each tolerance is met in proportion (0.3 m per unit rtol covers every figure above
        # with a margin of 2.5 or more), and tightening it pays off (by about 100 per step).
        assert all(err <= 0.3 * rtol for err, rtol in zip(e, (1e-6, 1e-8, 1e-10))), (name, e)
        assert e[0] > 10 * e[1] > 100 * e[2], (name, e)
    assert errors() == []


# --- b. the ME closed loop against the co-simulation Gauss-Seidel loop -------------------------

LOOPS = [("ADRC", "step"), ("PID", "step"), ("ADRC", "bump"), ("PID", "bump")]
# |du| <= GAIN * max |dx|: the commands differ only through the measurement, and the loop's
# largest gain from the measurement to the command is below this (PID: kp + ki + 2 kd =
# 1.2e5 V/m per sample; ADRC through its ESO: about 1.4e5 V/m measured).
GAIN = 1e6  # V/m


@pytest.mark.parametrize("controller,scenario", LOOPS)
def test_me_loop_reproduces_the_gauss_seidel_cosimulation(cs_runs, me_runs, controller, scenario):
    """Road held from sample to sample as cosim.py holds it: then the only difference is CVode's
    (measured: body 2.7e-12 / 1.1e-11 m on the ADRC / PID step, 1.4e-12 / 4.3e-12 m on the bump;
    commands 3.8e-7 / 2.1e-7 V and 8.3e-8 / 5.6e-8 V)."""
    cs, me = cs_runs(controller, scenario), me_runs(controller, scenario)
    # The controller sampled at start + k*h, counted, and nowhere else: the recorded instants
    # are the co-simulation's communication points.
    n = len(cs.time)
    assert np.array_equal(me.time, np.array([0.0 + k * H for k in range(n)]))
    np.testing.assert_allclose(me.time, cs.time, rtol=0, atol=1e-15)
    extra = sorted(set(me.events.tolist()) - set(me.time.tolist()))
    assert extra == ([BUMP_END] if scenario == "bump" else []), extra  # the road's events (its start is sample 100)
    for name in ("body_displacement", "wheel_displacement"):
        assert worst(me.plant[name], cs.plant[name]) <= 1e-8, name
    np.testing.assert_allclose(me.road_height, cs.road_height, rtol=0, atol=1e-15)
    # Same commands, to the rounding of the plant difference.
    assert me.voltage[0] == cs.voltage[0]  # both controllers see x(0) = 0 first
    assert worst(me.voltage, cs.voltage) <= GAIN * worst(me.plant["body_displacement"], cs.plant["body_displacement"])


TABLE_FIGURES = {  # metric: (scale to the README's unit, decimals shown there)
    "overshoot": (1e3, 3),
    "rise_time_50": (1, 3),
    "settling_time_5": (1, 3),
    "settling_time_2": (1, 3),
    "peak_body_displacement": (1e3, 3),
    "peak_suspension_deflection": (1e3, 3),
    "peak_tire_deflection": (1e3, 3),
    "rms_body_acceleration": (1, 3),
    "peak_voltage": (1, 2),
    "peak_current": (1, 3),
}


def table_row(trace):
    m = metrics(trace)
    return {k: None if m[k] is None else round(m[k] * scale, digits) for k, (scale, digits) in TABLE_FIGURES.items()}


def test_me_loop_gives_the_papers_table_and_claims(cs_runs, me_runs):
    for controller, scenario in LOOPS:
        assert table_row(me_runs(controller, scenario)) == table_row(cs_runs(controller, scenario)), (controller, scenario)
    assert_paper_claims(me_runs)


@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_continuous_road_changes_only_what_the_roads_hold_changes(cs_runs, me_runs, controller):
    """The road evaluated at every right-hand-side evaluation, as an ME importer does: the same
    samples and events, but the plant now sees the smooth bump rather than its 1 ms staircase.
    Measured: body differs from the co-simulation by 1.2e-5 m (ADRC) and 3.1e-5 m (PID); the
    staircase's steps kick the wheel-hop mode, so the peak tyre deflection falls from 1.296 to
    1.209 mm (ADRC) and from 1.298 to 1.261 mm (PID); body peaks stay 0.433 and 4.647 mm."""
    cs, held, smooth = cs_runs(controller, "bump"), me_runs(controller, "bump"), me_runs(controller, "bump", "continuous")
    assert np.array_equal(smooth.time, held.time) and np.array_equal(smooth.events, held.events)
    np.testing.assert_allclose(smooth.road_height, cs.road_height, rtol=0, atol=1e-15)  # at the samples
    difference = worst(smooth.plant["body_displacement"], cs.plant["body_displacement"])
    assert 1e-6 < difference < 1e-4, f"{difference:e} m"  # the road really moves between events
    before = smooth.plant["body_displacement"][smooth.time < 0.1]
    assert np.all(before == held.plant["body_displacement"][held.time < 0.1])  # flat before the bump
    row, cs_row = table_row(smooth), table_row(cs)
    assert row["peak_body_displacement"] == cs_row["peak_body_displacement"]
    assert row["peak_tire_deflection"] < cs_row["peak_tire_deflection"]


def test_paper_claims_hold_with_the_continuous_road(me_runs):
    assert_paper_claims(lambda controller, scenario: me_runs(controller, scenario, "continuous"))


# --- c. directional derivatives ---------------------------------------------------------------

TABLE_1 = dict(mb=5.6, mw=1.6, ks=420.0, cs=40.0, kt=48000.0, la=4.2e-3, ra=5.9, kf=8.2, kb=8.2)


def model_md(paper_sign=False):
    """A, B, C, D of MODEL.md with Table 1: s = [x, x', xw, xw', ia], u = [va, xr], and the
    outputs OUTPUTS. ve = kb (x' - xw') (energy-consistent) or kb (xw' - x') (the paper's)."""
    p = TABLE_1
    mb, mw, ks, cs, kt, la, ra, kf, kb = (p[k] for k in ("mb", "mw", "ks", "cs", "kt", "la", "ra", "kf", "kb"))
    emf = -1.0 if paper_sign else 1.0
    a = np.array(
        [
            [0, 1, 0, 0, 0],
            [-ks / mb, -cs / mb, ks / mb, cs / mb, kf / mb],
            [0, 0, 0, 1, 0],
            [ks / mw, cs / mw, -(ks + kt) / mw, -cs / mw, -kf / mw],
            [0, -emf * kb / la, 0, emf * kb / la, -ra / la],
        ]
    )
    b = np.array([[0, 0], [0, 0], [0, 0], [0, kt / mw], [1 / la, 0]])
    unit = np.eye(5)
    c = np.array(
        [
            unit[0],
            unit[1],
            a[1],
            unit[2],
            unit[3],
            unit[2] - unit[0],  # suspension deflection xw - x
            -unit[2],  # tyre deflection xr - xw
            unit[4],
            kf * unit[4],
            a[3],
            unit[0],  # the ideal sensor's reading
        ]
    )
    d = np.zeros((len(OUTPUTS), 2))
    d[OUTPUTS.index("body_acceleration")] = b[1]
    d[OUTPUTS.index("tire_deflection"), 1] = 1.0
    d[OUTPUTS.index("wheel_acceleration")] = b[3]
    return a, b, c, d


def jacobian(fmu, u, unknowns, knowns):
    """Column by column: getDirectionalDerivative with a unit seed on each known."""
    columns = []
    for j in range(len(knowns)):
        seed = [0.0] * len(knowns)
        seed[j] = 1.0
        columns.append(fmu.getDirectionalDerivative([u.vr[n] for n in unknowns], [u.vr[n] for n in knowns], seed))
    return np.array(columns).T


def assert_equal_to_rounding(got, expected, what):
    # Structural zeros exactly zero; every other entry to a few ulps.
    assert np.array_equal(got == 0, expected == 0), (what, got, expected)
    np.testing.assert_allclose(got, expected, rtol=4 * np.finfo(float).eps, atol=0, err_msg=what)


# A point away from rest and inputs that are not zero, so that every term counts.
STATE_POINT = [0.004, -0.03, 0.002, 0.05, 0.7]
INPUT_POINT = [3.0, 0.01]


def me_plant_at_point(u, instance_name, paper_sign=False):
    fmu = initialise(u.model(instance_name), u, booleans={"paper_back_emf_sign": paper_sign})
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    fmu.setTime(0.25)
    fmu.setContinuousStates(reals(5, STATE_POINT), 5)
    fmu.setReal([u.vr[n] for n in INPUTS], INPUT_POINT)
    return fmu


@pytest.mark.parametrize("paper_sign", [False, True])
def test_me_directional_derivatives_are_a_b_c_d(me, paper_sign):
    u = me["VcmQuarterCar"]
    fmu = me_plant_at_point(u, f"dd{paper_sign}", paper_sign)
    a, b, c, d = model_md(paper_sign)
    knowns = STATES + INPUTS
    assert_equal_to_rounding(jacobian(fmu, u, DERIVATIVES, knowns), np.hstack([a, b]), "[A B]")
    assert_equal_to_rounding(jacobian(fmu, u, OUTPUTS, knowns), np.hstack([c, d]), "[C D]")
    # A seed that is not a unit vector: J @ seed (each unknown a sum over the knowns).
    seed = [0.3, -1.2, 0.7, 2.0, -0.4, 1.5, -0.02]
    got = fmu.getDirectionalDerivative([u.vr[n] for n in DERIVATIVES], [u.vr[n] for n in knowns], seed)
    np.testing.assert_allclose(got, np.hstack([a, b]) @ seed, rtol=1e-14, atol=1e-14 * np.abs(np.hstack([a, b])).max())
    stop(fmu)


@pytest.mark.parametrize("paper_sign", [False, True])
def test_me_directional_derivatives_in_initialization_mode_use_the_chosen_sign(me, paper_sign):
    """Before initialisation [A B] comes from the parameters as they are set, the back-EMF sign
    included: the same matrix as after fmi2ExitInitializationMode."""
    u = me["VcmQuarterCar"]
    fmu = u.model(f"dd-init{paper_sign}")
    fmu.instantiate(callbacks=CALLBACKS)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setBoolean([u.vr["paper_back_emf_sign"]], [paper_sign])
    a, b, _, _ = model_md(paper_sign)
    knowns = STATES + INPUTS
    assert_equal_to_rounding(jacobian(fmu, u, DERIVATIVES, knowns), np.hstack([a, b]), "[A B] in Initialization Mode")
    fmu.exitInitializationMode()
    assert_equal_to_rounding(jacobian(fmu, u, DERIVATIVES, knowns), np.hstack([a, b]), "[A B] after it")
    stop(fmu)


def test_declared_dependencies_are_the_jacobians_sparsity(me):
    """<Derivatives> and <Outputs> list exactly the knowns with a non-zero entry."""
    u = me["VcmQuarterCar"]
    a, b, c, d = model_md()
    knowns = STATES + INPUTS
    rows = dict(zip(DERIVATIVES, np.hstack([a, b])))
    assert [x.variable.name for x in u.md.derivatives] == list(DERIVATIVES)
    assert [x.variable.derivative.name for x in u.md.derivatives] == list(STATES)
    for unknown in u.md.derivatives:
        expected = {k for k, v in zip(knowns, rows[unknown.variable.name]) if v != 0}
        assert {x.name for x in unknown.dependencies} == expected, unknown.variable.name
    output_rows = dict(zip(OUTPUTS, np.hstack([c, d])))
    # The limits' outputs are checked in the modes they act in (test_limits.py): off them, the
    # stops' and the friction's forces are 0 and the driver's voltage the command.
    limits_outputs = {"stop_force", "driver_voltage", "friction_force"}
    assert sorted(x.variable.name for x in u.md.outputs) == sorted(OUTPUTS + tuple(limits_outputs))
    for unknown in (x for x in u.md.outputs if x.variable.name not in limits_outputs):
        expected = {k for k, v in zip(knowns, output_rows[unknown.variable.name]) if v != 0}
        assert {x.name for x in unknown.dependencies} == expected, unknown.variable.name


def central_differences(fmu, u, read, n_out):
    """d(read())/d[states, inputs] by central differences at STATE_POINT, INPUT_POINT."""
    nominals = [0.01, 0.1, 0.01, 0.1, 1.0, 1.0, 0.01]
    point = STATE_POINT + INPUT_POINT
    jac = np.zeros((n_out, 7))
    for j in range(7):
        delta = 1e-4 * nominals[j]
        values = []
        for sign in (1, -1):
            moved = list(point)
            moved[j] += sign * delta
            fmu.setContinuousStates(reals(5, moved[:5]), 5)
            fmu.setReal([u.vr[n] for n in INPUTS], moved[5:])
            values.append(np.array(read()))
        jac[:, j] = (values[0] - values[1]) / (2 * delta)
    fmu.setContinuousStates(reals(5, STATE_POINT), 5)
    fmu.setReal([u.vr[n] for n in INPUTS], INPUT_POINT)
    return jac


def test_me_directional_derivatives_agree_with_central_differences(me):
    """The model is linear, so central differences are exact up to rounding (about 1e-12
    relative here); the directional derivatives must agree with them to 1e-9."""
    u = me["VcmQuarterCar"]
    fmu = me_plant_at_point(u, "fd")
    knowns = STATES + INPUTS

    def derivatives():
        dx = reals(5)
        fmu.getDerivatives(dx, 5)
        return list(dx)

    def outputs():
        return fmu.getReal([u.vr[n] for n in OUTPUTS])

    for read, unknowns in ((derivatives, DERIVATIVES), (outputs, OUTPUTS)):
        fd = central_differences(fmu, u, read, len(unknowns))
        dd = jacobian(fmu, u, unknowns, knowns)
        scale = np.abs(dd).max(axis=1, keepdims=True)
        assert np.all(np.abs(fd - dd) <= 1e-9 * scale), (unknowns, fd - dd)
    # And fmi2GetDerivatives itself is A s + B u of the transcription.
    a, b, *_ = model_md()
    expected = np.hstack([a, b]) @ (STATE_POINT + INPUT_POINT)
    np.testing.assert_allclose(derivatives(), expected, rtol=1e-13, atol=1e-13 * np.abs(expected).max())
    stop(fmu)


def test_cs_directional_derivatives_are_d_and_refuse_states(me):
    """Co-Simulation: outputs with respect to inputs only (FMI 2.0.4 §4.2.1): D, in which the
    road feeds tire_deflection (1) and wheel_acceleration (Kt/mw) through and the voltage
    nothing; central differences of fmi2GetReal across the inputs agree."""
    u = me["VcmQuarterCar"]
    fmu = initialise(u.slave("cs-dd"), u, reals={"voltage": 3.0, "road_height": 0.01})
    for k in range(20):
        fmu.doStep(k * H, H)
    *_, d = model_md()
    got = jacobian(fmu, u, OUTPUTS, INPUTS)
    assert_equal_to_rounding(got, d, "D")
    assert got[OUTPUTS.index("tire_deflection")].tolist() == [0.0, 1.0]
    assert got[OUTPUTS.index("wheel_acceleration")].tolist() == [0.0, pytest.approx(48000 / 1.6, rel=1e-15)]
    fd = np.zeros_like(got)
    for j, (name, delta) in enumerate(zip(INPUTS, (1e-3, 1e-6))):
        base = fmu.getReal([u.vr[name]])[0]
        values = []
        for sign in (1, -1):
            fmu.setReal([u.vr[name]], [base + sign * delta])
            values.append(np.array(fmu.getReal([u.vr[n] for n in OUTPUTS])))
        fmu.setReal([u.vr[name]], [base])
        fd[:, j] = (values[0] - values[1]) / (2 * delta)
    np.testing.assert_allclose(fd, d, rtol=1e-8, atol=1e-8)
    # A state as a known, or a local as an unknown, is refused with the reason.
    expect_error(fmu.getDirectionalDerivative, [u.vr["body_acceleration"]], [u.vr["body_displacement"]], [1.0],
                 text="is not an input: in Co-Simulation the knowns are inputs", instance="cs-dd")
    expect_error(fmu.getDirectionalDerivative, [u.vr["coil_current_rate"]], [u.vr["voltage"]], [1.0],
                 text="is not an output: in Co-Simulation the unknowns are outputs", instance="cs-dd")
    fmu.doStep(20 * H, H)  # nothing changed
    stop(fmu)


def test_directional_derivative_errors(me):
    u = me["VcmQuarterCar"]
    fmu = me_plant_at_point(u, "dd-errors")
    vr = u.vr
    expect_error(fmu.getDirectionalDerivative, [vr["body_acceleration"]], [vr["body_mass"]], [1.0],
                 text="no derivative of vr 4 (body_acceleration) with respect to vr 11 (body_mass)", instance="dd-errors")
    expect_error(fmu.getDirectionalDerivative, [vr["voltage"]], [vr["body_displacement"]], [1.0],
                 text="the unknowns must be outputs or state derivatives", instance="dd-errors")
    expect_error(fmu.getDirectionalDerivative, [vr["body_acceleration"]], [vr["body_velocity"]], [math.nan],
                 text="dvKnown[0] must be finite", instance="dd-errors")
    stop(fmu)
    for name in ("AdrcController", "PidController", "RoadProfile"):  # providesDirectionalDerivative="false"
        other = me[name]
        assert not other.md.modelExchange.providesDirectionalDerivative
        fmu = initialise(other.model(), other)
        output = next(v for v in other.md.modelVariables if v.causality == "output")
        expect_error(fmu.getDirectionalDerivative, [output.valueReference], [0], [1.0],
                     text="not supported (providesDirectionalDerivative=false)", instance=name)
        stop(fmu)


# --- d. the Model Exchange calling sequence -----------------------------------------------------


def n_states(u):
    return u.md.numberOfContinuousStates


def array(n):
    return reals(n) if n else None


@pytest.mark.parametrize("name", FMUS)
def test_me_calls_out_of_sequence_are_errors_that_change_nothing(me, name):
    u = me[name]
    nx = n_states(u)
    fails = functools.partial(expect_error, instance=name)
    fmu = u.model()
    fmu.instantiate(callbacks=CALLBACKS)
    illegal = "Illegal call sequence (state {})."
    fails(fmu.getDerivatives, array(nx), nx, text="fmi2GetDerivatives: " + illegal.format("Instantiated"))
    fails(fmu.enterEventMode, text="fmi2EnterEventMode: " + illegal.format("Instantiated"))
    fails(fmu.newDiscreteStates, text=illegal.format("Instantiated"))
    fails(fmu.setTime, 0.0, text=illegal.format("Instantiated"))
    fails(fmu.getContinuousStates, array(nx), nx, text=illegal.format("Instantiated"))
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fails(fmu.enterEventMode, text=illegal.format("InitializationMode"))
    fails(fmu.enterContinuousTimeMode, text=illegal.format("InitializationMode"))
    fails(fmu.getDerivatives, array(nx), nx, text=illegal.format("InitializationMode"))
    fmu.exitInitializationMode()  # -> Event Mode: the initial event
    fails(fmu.setContinuousStates, array(nx), nx, text="fmi2SetContinuousStates: " + illegal.format("EventMode"))
    fails(fmu.completedIntegratorStep, text=illegal.format("EventMode"))
    fails(fmu.exitInitializationMode, text=illegal.format("EventMode"))
    # A co-simulation function on a Model Exchange instance (the same shared library).
    cs_functions = u.slave("cs-functions")
    fails(cs_functions.fmi2DoStep, fmu.component, 0.0, H, 1,
          text="fmi2DoStep: not a function of this instance's interface "
          "(fmi2ModelExchange; it belongs to fmi2CoSimulation)")
    status = ctypes.c_double()
    fails(cs_functions.fmi2GetRealStatus, fmu.component, 2, ctypes.byref(status),
          text="not a function of this instance's interface")
    first = fmu.newDiscreteStates()  # the rejected calls changed nothing: the initial event still takes sample 0
    fmu.enterContinuousTimeMode()
    fails(fmu.newDiscreteStates, text="fmi2NewDiscreteStates: " + illegal.format("ContinuousTimeMode"))
    fails(fmu.enterContinuousTimeMode, text=illegal.format("ContinuousTimeMode"))
    fails(fmu.setTime, math.nan, text="fmi2SetTime: time must be finite, got NaN")
    fails(fmu.setTime, math.inf, text="time must be finite")
    # Wrong array lengths, each named.
    fails(fmu.getDerivatives, reals(nx + 1), nx + 1, text=f"derivatives has {nx + 1} elements, but this model has {nx}")
    fails(fmu.setContinuousStates, reals(nx + 1), nx + 1, text=f"x has {nx + 1} elements, but this model has {nx}")
    fails(fmu.getContinuousStates, reals(nx + 2), nx + 2, text=f"x has {nx + 2} elements")
    fails(fmu.getNominalsOfContinuousStates, reals(nx + 1), nx + 1, text=f"x_nominal has {nx + 1} elements")
    ni = u.md.numberOfEventIndicators
    fails(fmu.getEventIndicators, reals(ni + 1), ni + 1,
          text=f"eventIndicators has {ni + 1} elements, but this model has {ni}")
    assert fmu.completedIntegratorStep() == (False, False)
    fmu.enterEventMode()
    assert fmu.newDiscreteStates() == first  # at the same time: nothing new
    fmu.terminate()
    fails(fmu.setTime, 0.0, text=illegal.format("Terminated"))
    fails(fmu.enterEventMode, text=illegal.format("Terminated"))
    fmu.getDerivatives(array(nx), nx)  # allowed when terminated
    fmu.freeInstance()
    cs_functions.freeLibrary()


def test_me_function_on_a_cs_instance_is_an_error(me):
    u = me["VcmQuarterCar"]
    cs = initialise(u.slave("cs"), u)
    me_functions = u.model("me-functions")
    expect_error(me_functions.fmi2SetTime, cs.component, 0.0,
                 text="fmi2SetTime: not a function of this instance's interface (fmi2CoSimulation; it belongs to fmi2ModelExchange)",
                 instance="cs")
    expect_error(me_functions.fmi2GetDerivatives, cs.component, reals(5), 5, instance="cs",
                 text="not a function of this instance's interface")
    cs.doStep(0.0, H)
    stop(cs)
    me_functions.freeLibrary()


def test_plant_states_and_parameters_are_guarded(me):
    u = me["VcmQuarterCar"]
    fails = functools.partial(expect_error, instance="guarded")
    fmu = initialise(u.model("guarded"), u, reals={"voltage": 2.0})
    fails(fmu.setReal, [u.vr["body_mass"]], [6.0], text="variable body_mass (vr 11) is fixed and cannot be set in state EventMode")
    fails(fmu.setBoolean, [u.vr["paper_back_emf_sign"]], [True], text="cannot be set in state EventMode")
    fails(fmu.setReal, [u.vr["body_displacement"]], [0.01], text="body_displacement (vr 2) cannot be set")
    assert fmu.getReal([u.vr["body_mass"]]) == [5.6]
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    fails(fmu.setReal, [u.vr["body_mass"]], [6.0], text="cannot be set in state ContinuousTimeMode")
    fmu.setContinuousStates(reals(5, STATE_POINT), 5)
    before_x, before_dx = reals(5), reals(5)
    fmu.getContinuousStates(before_x, 5)
    fmu.getDerivatives(before_dx, 5)
    for i in range(5):
        bad = list(STATE_POINT)
        bad[i] = math.nan if i % 2 == 0 else -math.inf
        fails(fmu.setContinuousStates, reals(5, bad), 5, text=f"state {STATES[i]} (x[{i}]) must be finite")
    fails(fmu.setContinuousStates, None, 5, text="NULL")
    fails(fmu.setReal, [u.vr["voltage"]], [math.nan], text="voltage")
    after_x, after_dx = reals(5), reals(5)
    fmu.getContinuousStates(after_x, 5)
    fmu.getDerivatives(after_dx, 5)
    assert list(after_x) == STATE_POINT and list(after_dx) == list(before_dx) and list(before_x) == STATE_POINT
    nominals = reals(5)
    fmu.getNominalsOfContinuousStates(nominals, 5)
    assert list(nominals) == [0.01, 0.1, 0.01, 0.1, 1.0]
    stop(fmu)


@pytest.mark.parametrize("name", ["VcmQuarterCar", "AdrcController"])
def test_legal_me_sequence_and_reset(me, name):
    """The whole sequence of FMI 2.0.4 §3.2.3; then fmi2Reset from Continuous-Time Mode
    returns to Instantiated with the start values, and a second run is the first again."""
    u = me[name]
    nx = n_states(u)
    inputs = {"VcmQuarterCar": {"voltage": 5.0}, "AdrcController": {"reference": 0.02}}[name]
    out = [v.valueReference for v in u.md.modelVariables if v.causality == "output"]

    def run(fmu):
        trace = []
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([u.vr[k] for k in inputs], list(inputs.values()))
        fmu.exitInitializationMode()
        t = 0.0
        for k in range(5):
            *_, defined, next_time = fmu.newDiscreteStates()
            fmu.enterContinuousTimeMode()
            t_next = next_time if defined else t + H
            x, dx = reals(nx), reals(nx)
            for t_i in np.linspace(t, t_next, 4)[1:]:  # explicit Euler, enough for a sequence
                fmu.setTime(float(t_i))
                if nx:
                    fmu.getContinuousStates(x, nx)
                    fmu.getDerivatives(dx, nx)
                    fmu.setContinuousStates(reals(nx, [a + (t_next - t) / 3 * b for a, b in zip(x, dx)]), nx)
                assert fmu.completedIntegratorStep() == (False, False)
            fmu.enterEventMode()
            t = t_next
            trace.append(fmu.getReal(out))
        return trace

    fmu = u.model()
    fmu.instantiate(callbacks=CALLBACKS)
    first = run(fmu)
    assert any(v != 0.0 for row in first for v in row)
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    assert fmu.reset() == fmi2OK
    expect_error(fmu.getDerivatives, array(nx), nx, text="Illegal call sequence (state Instantiated).", instance=name)
    MESSAGES.clear()
    assert run(fmu) == first
    fmu.terminate()
    assert fmu.reset() == fmi2OK  # and from Terminated
    assert run(fmu) == first
    stop(fmu)
    assert errors() == []


def test_invalid_parameter_at_exit_initialisation_poisons_until_reset(me):
    u = me["RoadProfile"]
    fmu = u.model("bad")
    fmu.instantiate(callbacks=CALLBACKS)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([u.vr["bump_frequency"]], [-1.0])
    expect_error(fmu.exitInitializationMode, text="parameter bump_frequency = -1", instance="bad")
    expect_error(fmu.newDiscreteStates, text="Illegal call sequence (state Error).", instance="bad")
    assert fmu.reset() == fmi2OK
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()  # start values again: valid
    assert fmu.newDiscreteStates()[4:] == (True, 0.1)  # the default bump's start
    stop(fmu)


# --- e. FMU state in Model Exchange ------------------------------------------------------------


class Loop:
    """A small ME closed loop (PID, bump, plant under CVode at rtol 1e-8), stepped event by event
    so that its FMU states can be taken in Event Mode and in Continuous-Time Mode."""

    def __init__(self, fmu_dir, tag):
        self.road = me_cosim.MeFmu(fmu_dir / "RoadProfile.fmu", f"road{tag}", {"profile": 1}, CALLBACKS)
        self.ctrl = me_cosim.MeFmu(fmu_dir / "PidController.fmu", f"ctrl{tag}", None, CALLBACKS)
        self.plant = me_cosim.MeFmu(fmu_dir / "VcmQuarterCar.fmu", f"plant{tag}", None, CALLBACKS)
        self.fmus = (self.road, self.ctrl, self.plant)
        road_vr, plant_vr = [self.road.vr("road_height")], [self.plant.vr("road_height")]

        def road_to_plant(t):
            self.road.slave.setTime(t)
            self.plant.slave.setReal(plant_vr, self.road.slave.getReal(road_vr))

        self.solver = me_cosim.PlantSolver(self.plant, 1e-8, 0.0, road_to_plant)
        self.t = 0.0

    def event(self):
        """Event Mode at self.t; returns the next event time and what it recorded."""
        (xr,) = self.road.get("road_height")
        next_road = self.road.update()
        self.plant.set(road_height=xr)
        outputs = self.plant.get(*PLANT_OUTPUTS)
        self.ctrl.set(reference=0.0, measured_displacement=outputs[0])
        next_sample = self.ctrl.update()
        voltage = self.ctrl.get("voltage")
        self.plant.set(voltage=voltage[0])
        self.plant.update()
        return min(t for t in (next_sample, next_road) if t is not None), [self.t, *outputs, *voltage]

    def flow(self, t_to):
        """Continuous-Time Mode (entered if needed) from self.t to t_to."""
        self.solver.advance(self.t, t_to)
        self.t = t_to
        for fmu in self.fmus:
            fmu.slave.setTime(t_to)

    def enter_ct(self):
        for fmu in self.fmus:
            fmu.slave.enterContinuousTimeMode()

    def enter_event(self):
        for fmu in self.fmus:
            fmu.slave.enterEventMode()

    def run_events(self, n, next_time):
        """From Continuous-Time Mode at self.t: n events, the first at next_time."""
        rows = []
        for _ in range(n):
            self.flow(next_time)
            self.enter_event()
            next_time, row = self.event()
            rows.append(row)
            self.enter_ct()
        return rows, next_time

    def save(self):
        return [fmu.slave.getFMUstate() for fmu in self.fmus], self.t

    def restore(self, saved):
        states, self.t = saved
        for fmu, state in zip(self.fmus, states):
            fmu.slave.setFMUstate(state)

    def close(self):
        for fmu in self.fmus:
            fmu.close()


def test_me_fmu_state_in_event_and_continuous_time_mode(fmu_dir):
    """Saved in Event Mode (at the bump's start, before the event is handled) and in
    Continuous-Time Mode (half-way between two samples): continuing, restoring and continuing
    again gives the same trace bit for bit, also in a second loop restored from serialized states."""
    loop = Loop(fmu_dir, "")
    next_time, _ = loop.event()  # the initial event
    loop.enter_ct()
    _, next_time = loop.run_events(99, next_time)  # to the event at 0.099
    loop.flow(0.1)
    loop.enter_event()
    at_event = loop.save()
    next_time, row = loop.event()
    loop.enter_ct()
    rows, _ = loop.run_events(20, next_time)
    first = [row] + rows
    loop.restore(at_event)
    expect_error(loop.plant.slave.setContinuousStates, reals(5), 5, text="Illegal call sequence (state EventMode).", instance="plant")
    MESSAGES.clear()
    next_time, row = loop.event()
    loop.enter_ct()
    rows, next_time = loop.run_events(20, next_time)
    assert [row] + rows == first
    # Continuous-Time Mode, between the samples at 0.12 and 0.121.
    loop.flow(0.1205)
    in_ct = loop.save()
    serialized = [fmu.slave.serializeFMUstate(state) for fmu, state in zip(loop.fmus, in_ct[0])]
    second, _ = loop.run_events(30, next_time)
    loop.restore(in_ct)
    expect_error(loop.ctrl.slave.newDiscreteStates, text="Illegal call sequence (state ContinuousTimeMode).", instance="ctrl")
    MESSAGES.clear()
    again, _ = loop.run_events(30, next_time)
    assert again == second and len({r[-1] for r in second}) > 20  # the commands move
    # Into another loop, reset to Instantiated first: the run continues identically.
    other = Loop(fmu_dir, "-other")
    for fmu, blob in zip(other.fmus, serialized):
        fmu.slave.reset()
        fmu.slave.setFMUstate(fmu.slave.deSerializeFMUstate(blob))
    other.t = in_ct[1]
    elsewhere, _ = other.run_events(30, next_time)
    assert elsewhere == second
    loop.close()
    other.close()
    assert errors() == []


def test_a_cs_state_cannot_be_set_into_an_me_instance(me):
    u = me["VcmQuarterCar"]
    fails = functools.partial(expect_error, instance="me-state")
    cs = initialise(u.slave("cs-state"), u, reals={"voltage": 4.0})
    for k in range(10):
        cs.doStep(k * H, H)
    cs_state = cs.getFMUstate()
    blob = cs.serializeFMUstate(cs_state)
    model = initialise(u.model("me-state"), u)
    model.newDiscreteStates()
    fails(model.deSerializeFMUstate, blob, text="cannot deserialize this FMU state: "
          "it is a state of an fmi2CoSimulation instance and this one is fmi2ModelExchange")
    fails(model.setFMUstate, cs_state,
          text="cannot restore this FMU state: it is a state of an fmi2CoSimulation instance")
    # Nothing changed: still at rest in Event Mode, ready for Continuous-Time Mode.
    x = reals(5)
    model.getContinuousStates(x, 5)
    assert list(x) == [0.0] * 5
    model.enterContinuousTimeMode()
    # And the other way round.
    me_blob = model.serializeFMUstate(model.getFMUstate())
    expect_error(cs.deSerializeFMUstate, me_blob, instance="cs-state",
                 text="it is a state of an fmi2ModelExchange instance and this one is fmi2CoSimulation")
    cs.doStep(10 * H, H)
    stop(cs)
    stop(model)


# --- f. the time events --------------------------------------------------------------------------


def follow_events(fmu, n, at=None):
    """n events, each at the announced time (or at(k)); the announcements after each."""
    announced = []
    for k in range(n):
        *_, defined, next_time = fmu.newDiscreteStates()
        announced.append(next_time if defined else None)
        fmu.enterContinuousTimeMode()
        t = at(k) if at else next_time
        fmu.setTime(t)
        fmu.enterEventMode()
    return announced


@pytest.mark.parametrize("start,h", [(0.0, 0.001), (0.25, 0.0005), (0.1, 0.002)])
@pytest.mark.parametrize("name", ["AdrcController", "PidController"])
def test_controllers_announce_counted_sample_instants(me, name, start, h):
    """After the event at start + k*h the next event is start + (k+1)*h, computed as a product
    (not accumulated: after 1000 events exactly start + 1000*h); each event takes the sample the
    co-simulation's doStep takes, bit for bit."""
    u = me[name]
    inputs = [u.vr["reference"], u.vr["measured_displacement"]]
    model = initialise(u.model("me"), u, reals={"sample_time": h}, start_time=start)
    slave = initialise(u.slave("cs"), u, reals={"sample_time": h}, start_time=start)
    for k in range(1000):
        measurement = 0.003 * math.sin(0.05 * k)
        model.setReal(inputs, [0.02, measurement])
        slave.setReal(inputs, [0.02, measurement])
        *_, defined, next_time = model.newDiscreteStates()
        slave.doStep(start + k * h, h)
        assert defined and next_time == start + (k + 1) * h, (k, next_time)
        assert model.getReal([u.vr["voltage"]]) == slave.getReal([u.vr["voltage"]]), k
        model.enterContinuousTimeMode()
        model.setTime(next_time)
        model.enterEventMode()
    assert next_time == start + 1000 * h
    # An accumulating master (t += h drifts off start + k*h) still gets one sample per event
    # and counted announcements; an event between instants or repeated takes nothing.
    held = model.getReal([u.vr["voltage"]])
    model.setReal(inputs, [0.02, 0.0])
    t = next_time
    for k in range(100):
        *_, defined, announced = model.newDiscreteStates()
        assert announced == start + (1001 + k) * h, (k, announced)
        model.enterContinuousTimeMode()
        t += h
        model.setTime(t)
        model.enterEventMode()
    model.newDiscreteStates()
    voltage = model.getReal([u.vr["voltage"]])
    assert voltage != held
    model.enterContinuousTimeMode()
    model.setTime(t + 0.4 * h)
    model.enterEventMode()
    model.setReal(inputs, [0.02, 0.005])
    assert model.newDiscreteStates()[5] == start + 1101 * h
    assert model.newDiscreteStates()[5] == start + 1101 * h
    assert model.getReal([u.vr["voltage"]]) == voltage
    stop(model)
    stop(slave)
    assert errors() == []


@pytest.mark.parametrize(
    "integers,reals_,start,expected",
    [
        ({"profile": 1}, {}, 0.0, [0.1, BUMP_END, None]),
        ({"profile": 1}, {"bump_start": 0.25, "bump_frequency": 5.0}, 0.0, [0.25, 0.25 + math.pi / 5, None]),
        ({"profile": 1}, {}, 0.2, [BUMP_END, None]),  # started inside the bump
        ({"profile": 1}, {}, 0.5, [None]),  # after it
        ({"profile": 0}, {}, 0.0, [None]),
        ({"profile": 2}, {}, 0.0, [None]),
        ({"profile": 3}, {}, 0.0, [None]),
    ],
)
def test_road_announces_the_bumps_start_and_end_only(me, integers, reals_, start, expected):
    u = me["RoadProfile"]
    fmu = initialise(u.model(), u, integers=integers, reals=reals_, start_time=start)
    announced = follow_events(fmu, len(expected), at=lambda k: expected[k] if expected[k] is not None else 1.0)
    assert announced == expected
    if integers["profile"] == 1 and start == 0.0:
        # The height is 0 at both events (the slope jumps there); an event before the bump
        # (a controller's, say) announces the start again.
        fmu.enterContinuousTimeMode()
        fmu.setTime(0.05)
        fmu.enterEventMode()
        assert fmu.newDiscreteStates()[4:] == (True, expected[0])
        for t in expected[:2]:
            fmu.setTime(t)
            assert fmu.getReal([u.vr["road_height"]])[0] == pytest.approx(0.0, abs=1e-17)
    stop(fmu)
