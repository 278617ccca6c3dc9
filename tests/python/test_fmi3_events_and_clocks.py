"""FMI 3.0 beyond plain stepping: Co-Simulation with event mode (the controllers' samples and
the bump's edges handed to the importer's Event Mode), Scheduled Execution of the controllers
through their sample clock, and adjoint derivatives, each against the FMI 2.0 FMUs or the
directional derivatives, run by fmpy (its `simulate_fmu` and its low-level classes)."""

import ctypes
import math

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3ScheduledExecution, FMU3Slave, fmi3LogMessageCallback

FMUS = ("AdrcController", "PidController", "VcmQuarterCar", "RoadProfile")
CONTROLLERS = ("AdrcController", "PidController")
H = 0.001


@pytest.fixture(scope="session")
def fmi3_dir(fmu_dir):
    return fmu_dir / "fmi3"


class Messages:
    def __init__(self):
        self.seen = []
        self.callback = fmi3LogMessageCallback(lambda env, status, category, message: self.seen.append(
            (status, category.decode(), message.decode())))

    def last(self) -> str:
        return self.seen[-1][2] if self.seen else ""


def open_fmu(folder, name, cls, tmp_path, label, **instantiate):
    """An instantiated FMU of `folder` through `cls`, its value references and its messages."""
    path = folder / f"{name}.fmu"
    md = read_model_description(str(path))
    fmu = cls(guid=md.guid, unzipDirectory=extract(str(path), unzipdir=str(tmp_path / label)),
              modelIdentifier=name, instanceName=label)
    messages = Messages()
    if cls.__module__ == "fmpy.fmi2":  # FMU2Slave, FMU2Model: fmpy's own logger
        fmu.instantiate(**instantiate)
    else:
        fmu.instantiate(logMessage=messages.callback, **instantiate)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vr, messages, md


def initialise(fmu, fmi3=True):
    if fmi3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()


def terminate_and_free(*fmus):
    for fmu in fmus:
        fmu.terminate()
        fmu.freeInstance()


def status_of(fmu, function, *args) -> int:
    return getattr(fmu.dll, function)(fmu.component, *args)


# --- Co-Simulation with event mode ------------------------------------------------------------


@pytest.mark.parametrize("name", FMUS)
def test_simulate_fmu_in_event_mode_equals_the_fmi2_fmu_bit_for_bit(fmi3_dir, name):
    """fmpy's master with `use_event_mode`: it enters Event Mode whenever a step ends on an
    event and records the outputs before and after it. Before, they equal the FMI 2.0 FMU's at
    the same time; after, a controller's equal FMI 2.0's one step later (the sample at t is
    taken in Event Mode at t instead of in the next doStep), and the road's are unchanged. The
    RoadProfile runs as a bump, whose start is an event on the grid."""
    start = {"AdrcController": {"reference": 0.02}, "PidController": {"reference": 0.02},
             "VcmQuarterCar": {"voltage": 1.0}, "RoadProfile": {"profile": 1}}[name]
    events = simulate_fmu(str(fmi3_dir / f"{name}.fmu"), fmi_type="CoSimulation", start_values=start,
                          use_event_mode=True, output_interval=H)
    fmi2 = simulate_fmu(str(fmi3_dir.parent / f"{name}.fmu"), fmi_type="CoSimulation", start_values=start,
                        output_interval=H)
    columns = [c for c in fmi2.dtype.names if c != "time"]
    assert any(np.ptp(fmi2[c]) > 0 for c in columns)
    row = lambda r: tuple(float(r[c]) for c in columns)
    fmi2_at = {float(r["time"]): row(r) for r in fmi2}
    before, after = {}, {}
    for r in events:
        (after if float(r["time"]) in before else before)[float(r["time"])] = row(r)
    times = sorted(fmi2_at)
    assert sorted(before) == times
    sampled = name in CONTROLLERS
    # After initialization the initial event has been handled: sample 0 is taken.
    assert before[0.0] == (fmi2_at[times[1]] if sampled else fmi2_at[0.0])
    assert all(before[t] == fmi2_at[t] for t in times[1:]), name
    if sampled:
        assert len(after) == len(times) - 1  # every step ends on a sample instant
        assert all(after[t] == fmi2_at[n] for t, n in zip(times[1:-1], times[2:]))
    else:
        assert all(after[t] == before[t] for t in after)
        assert len(after) == (1 if name == "RoadProfile" else 0)


def run_event_mode_loop(fmi3_dir, tmp_path, controller, steps=400):
    """Controller in event mode and plant, Gauss-Seidel at 1 ms: at each event the controller
    reads the plant's displacement in Event Mode and samples; the plant then steps with the
    command. Returns the voltages and body displacements."""
    c, cvr, _, _ = open_fmu(fmi3_dir, controller, FMU3Slave, tmp_path, "c", eventModeUsed=True)
    p, pvr, _, _ = open_fmu(fmi3_dir, "VcmQuarterCar", FMU3Slave, tmp_path, "p")
    c.enterInitializationMode(startTime=0.0)
    c.setFloat64([cvr["reference"]], [0.02])
    c.exitInitializationMode()
    initialise(p)
    y = p.getFloat64([pvr["body_displacement"]])[0]
    c.setFloat64([cvr["measured_displacement"]], [y])
    _, _, _, _, defined, next_event = c.updateDiscreteStates()
    assert defined and next_event == H
    c.enterStepMode()
    voltages, ys = [], []
    for k in range(steps):
        t = k * H
        u = c.getFloat64([cvr["voltage"]])[0]
        p.setFloat64([pvr["voltage"], pvr["road_height"]], [u, 0.01 * (t >= 0.1)])
        p.doStep(t, H)
        y = p.getFloat64([pvr["body_displacement"]])[0]
        event, terminate, early, last = c.doStep(t, H)
        assert (event, terminate, early) == (True, False, False) and last == pytest.approx(t + H, abs=1e-15)
        c.enterEventMode()
        c.setFloat64([cvr["measured_displacement"]], [y])
        again, _, _, _, defined, next_event = c.updateDiscreteStates()
        assert not again and defined and next_event == pytest.approx((k + 2) * H, rel=1e-12)
        c.enterStepMode()
        voltages.append(u)
        ys.append(y)
    terminate_and_free(c, p)
    return voltages, ys


def run_plain_loop(folder, tmp_path, controller, fmi3, steps=400):
    """The same loop without events: the controller samples inside its doStep."""
    cls = FMU3Slave if fmi3 else FMU2Slave
    c, cvr, _, _ = open_fmu(folder, controller, cls, tmp_path, "c2")
    p, pvr, _, _ = open_fmu(folder, "VcmQuarterCar", cls, tmp_path, "p2")
    set_real = (lambda f, vrs, vals: f.setFloat64(vrs, vals)) if fmi3 else (lambda f, vrs, vals: f.setReal(vrs, vals))
    get_real = (lambda f, vrs: f.getFloat64(vrs)) if fmi3 else (lambda f, vrs: f.getReal(vrs))
    set_real(c, [cvr["reference"]], [0.02])
    initialise(c, fmi3)
    initialise(p, fmi3)
    y = get_real(p, [pvr["body_displacement"]])[0]
    voltages, ys = [], []
    for k in range(steps):
        t = k * H
        set_real(c, [cvr["measured_displacement"]], [y])
        c.doStep(t, H)
        u = get_real(c, [cvr["voltage"]])[0]
        set_real(p, [pvr["voltage"], pvr["road_height"]], [u, 0.01 * (t >= 0.1)])
        p.doStep(t, H)
        y = get_real(p, [pvr["body_displacement"]])[0]
        voltages.append(u)
        ys.append(y)
    terminate_and_free(c, p)
    return voltages, ys


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_closed_loop_in_event_mode_equals_the_fmi2_loop_bit_for_bit(fmi3_dir, tmp_path, controller):
    events = run_event_mode_loop(fmi3_dir, tmp_path, controller)
    fmi2 = run_plain_loop(fmi3_dir.parent, tmp_path, controller, fmi3=False)
    assert events == fmi2
    assert max(abs(y) for y in fmi2[1]) > 1e-4 and max(abs(u) for u in fmi2[0]) > 0.1


def test_a_step_across_sample_instants_takes_them_as_fmi2_does(fmi3_dir, tmp_path):
    """Steps of 2.5 ms in event mode (no early return): the instants inside a step are taken
    there with the inputs of its start, an instant at a step's end is left to Event Mode; the
    voltages equal FMI 2.0's for the same communication points and inputs."""
    steps = [0.0025, 0.0005, 0.0025, 0.0005, 0.001, 0.003]
    results = {}
    for label, cls, kwargs in [("events", FMU3Slave, {"eventModeUsed": True}), ("fmi2", FMU2Slave, {})]:
        folder = fmi3_dir if cls is FMU3Slave else fmi3_dir.parent
        c, vr, _, _ = open_fmu(folder, "AdrcController", cls, tmp_path, label, **kwargs)
        set_real = c.setFloat64 if cls is FMU3Slave else c.setReal
        get_real = c.getFloat64 if cls is FMU3Slave else c.getReal
        set_real([vr["reference"]], [0.02])
        initialise(c, cls is FMU3Slave)
        if label == "events":
            set_real([vr["measured_displacement"]], [0.001 * math.sin(1)])  # as FMI 2.0's first step
            c.updateDiscreteStates()
            c.enterStepMode()
        t, out, flags = 0.0, [], []
        for k, h in enumerate(steps):
            measured = 0.001 * math.sin(k + 1)
            if label == "fmi2" or not flags or not flags[-1]:
                set_real([vr["measured_displacement"]], [measured])
            if label == "events":
                event, _, _, _ = c.doStep(t, h)
                flags.append(event)
            else:
                c.doStep(t, h)
            t += h
            # After the step, before Event Mode takes the instant at its end.
            out.append(get_real([vr["voltage"], vr["disturbance_estimate"]]))
            if label == "events" and event:
                c.enterEventMode()
                set_real([vr["measured_displacement"]], [0.001 * math.sin(k + 2)])  # FMI 2.0's next input
                c.updateDiscreteStates()
                c.enterStepMode()
        results[label] = (out, flags)
        c.freeInstance()
    # Ends at 2.5, 3, 5.5, 6, 7 and 10 ms: the instants 3, 6, 7 and 10 ms are at step ends.
    assert results["events"][1] == [False, True, False, True, True, True]
    assert results["events"][0] == results["fmi2"][0]
    assert len({tuple(v) for v in results["fmi2"][0]}) == len(steps) - 2  # the two short steps take none


def test_event_mode_calls_are_refused_without_event_mode_and_with_a_message(fmi3_dir, tmp_path):
    c, vr, messages, _ = open_fmu(fmi3_dir, "AdrcController", FMU3Slave, tmp_path, "plain")
    initialise(c)
    assert status_of(c, "fmi3EnterEventMode") == 3
    assert "eventModeUsed = false" in messages.last(), messages.seen
    c.doStep(0.0, H)  # still usable
    c.freeInstance()
    e, vr, messages, _ = open_fmu(fmi3_dir, "AdrcController", FMU3Slave, tmp_path, "events", eventModeUsed=True)
    initialise(e)
    # Still in the initial Event Mode: no step before fmi3EnterStepMode.
    flags = [ctypes.c_bool() for _ in range(3)]
    last = ctypes.c_double()
    status = status_of(e, "fmi3DoStep", ctypes.c_double(0.0), ctypes.c_double(H), ctypes.c_bool(True),
                       *[ctypes.byref(f) for f in flags], ctypes.byref(last))
    assert status == 3 and "Illegal call sequence (state EventMode)" in messages.last(), messages.seen
    e.updateDiscreteStates()
    e.enterStepMode()
    assert status_of(e, "fmi3EnterStepMode") == 3 and "state StepComplete" in messages.last()
    e.freeInstance()


def test_an_event_mode_state_restores_with_its_next_event_in_a_fresh_instance(fmi3_dir, tmp_path):
    """The announced next event is part of the FMI 3.0 state: a fresh event-mode instance given
    the serialized state signals the same events and gives the same voltages."""
    def advance(c, vr, k0, n):
        out = []
        for k in range(k0, k0 + n):
            event, _, _, _ = c.doStep(k * H, H)
            assert event
            c.enterEventMode()
            c.setFloat64([vr["measured_displacement"]], [0.002 * math.sin(0.05 * k)])
            c.updateDiscreteStates()
            c.enterStepMode()
            out.append(c.getFloat64([vr["voltage"]])[0])
        return out

    a, vr, _, _ = open_fmu(fmi3_dir, "AdrcController", FMU3Slave, tmp_path, "a", eventModeUsed=True)
    a.enterInitializationMode(startTime=0.0)
    a.setFloat64([vr["reference"]], [0.02])
    a.exitInitializationMode()
    a.updateDiscreteStates()
    a.enterStepMode()
    advance(a, vr, 0, 30)
    blob = a.serializeFMUState(a.getFMUState())
    expected = advance(a, vr, 30, 30)
    b, _, _, _ = open_fmu(fmi3_dir, "AdrcController", FMU3Slave, tmp_path, "b", eventModeUsed=True)
    b.setFMUState(b.deserializeFMUState(blob))
    assert advance(b, vr, 30, 30) == expected
    # The state does not restore into an instance without event mode.
    c, _, messages, _ = open_fmu(fmi3_dir, "AdrcController", FMU3Slave, tmp_path, "c")
    with pytest.raises(Exception):
        c.deserializeFMUState(blob)
    assert "(eventModeUsed)" in messages.last(), messages.seen
    for fmu in (a, b, c):
        fmu.freeInstance()


# --- Scheduled Execution ----------------------------------------------------------------------


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_scheduled_execution_closed_loop_equals_the_fmi2_loop_bit_for_bit(fmi3_dir, tmp_path, controller):
    """The controller through FMU3ScheduledExecution, its partition activated at each 1 ms tick
    of its clock (whose interval fmi3GetIntervalDecimal reports), the plant in Co-Simulation:
    the voltages and displacements equal the FMI 2.0 loop's."""
    c, cvr, _, md = open_fmu(fmi3_dir / "scheduled", controller, FMU3ScheduledExecution, tmp_path, "se")
    clock = next(v for v in md.modelVariables if v.type == "Clock")
    assert (clock.name, clock.causality, clock.intervalVariability) == ("sample_clock", "input", "fixed")
    p, pvr, _, _ = open_fmu(fmi3_dir, "VcmQuarterCar", FMU3Slave, tmp_path, "p")
    c.enterInitializationMode(startTime=0.0)
    c.setFloat64([cvr["reference"]], [0.02])
    c.exitInitializationMode()
    initialise(p)
    intervals, qualifiers = (ctypes.c_double * 1)(), (ctypes.c_int * 1)()
    c.getIntervalDecimal((ctypes.c_uint * 1)(clock.valueReference), intervals, qualifiers)
    assert (intervals[0], qualifiers[0]) == (H, 2)
    y = p.getFloat64([pvr["body_displacement"]])[0]
    voltages, ys = [], []
    for k in range(400):
        t = k * intervals[0]
        c.setFloat64([cvr["measured_displacement"]], [y])
        c.activateModelPartition(clock.valueReference, t)
        u = c.getFloat64([cvr["voltage"]])[0]
        p.setFloat64([pvr["voltage"], pvr["road_height"]], [u, 0.01 * (t >= 0.1)])
        p.doStep(t, H)
        y = p.getFloat64([pvr["body_displacement"]])[0]
        voltages.append(u)
        ys.append(y)
    terminate_and_free(c)
    assert (voltages, ys) == run_plain_loop(fmi3_dir.parent, tmp_path, controller, fmi3=False)


def test_scheduled_execution_refuses_what_it_cannot_do_with_a_message(fmi3_dir, tmp_path):
    # The plant has no clock: no Scheduled Execution.
    with pytest.raises(Exception, match="Failed to instantiate"):
        open_fmu(fmi3_dir, "VcmQuarterCar", FMU3ScheduledExecution, tmp_path, "plant")
    # The clock-free FMU offers no Scheduled Execution either: only the scheduled/ one does.
    with pytest.raises(Exception, match="Failed to instantiate"):
        open_fmu(fmi3_dir, "PidController", FMU3ScheduledExecution, tmp_path, "plain")
    c, vr, messages, md = open_fmu(fmi3_dir / "scheduled", "PidController", FMU3ScheduledExecution, tmp_path, "se")
    clock = next(v.valueReference for v in md.modelVariables if v.type == "Clock")
    # Before initialization no partition runs.
    assert status_of(c, "fmi3ActivateModelPartition", ctypes.c_uint(clock), ctypes.c_double(0.0)) == 3
    assert "Illegal call sequence (state Instantiated)" in messages.last()
    initialise(c)
    for bad_clock, bad_time, expected in [(clock + 1, 0.0, "is not a clock"), (vr["voltage"], 0.0, "is not a clock"),
                                          (clock, math.nan, "activationTime must be finite")]:
        assert status_of(c, "fmi3ActivateModelPartition", ctypes.c_uint(bad_clock), ctypes.c_double(bad_time)) == 3
        assert expected in messages.last(), messages.seen
    assert c.getFloat64([vr["voltage"]]) == [0.0]  # nothing ran
    c.setFloat64([vr["reference"], vr["measured_displacement"]], [0.01, 0.0])
    c.activateModelPartition(clock, 0.0)
    first = c.getFloat64([vr["voltage"]])[0]
    assert first != 0.0
    # One activation per instant: a second at the same time is refused and takes no sample.
    c.setFloat64([vr["measured_displacement"]], [0.005])
    assert status_of(c, "fmi3ActivateModelPartition", ctypes.c_uint(clock), ctypes.c_double(0.0)) == 3
    assert "already activated at 0" in messages.last(), messages.seen
    assert c.getFloat64([vr["voltage"]]) == [first]
    c.activateModelPartition(clock, H)
    # Co-Simulation's and Model Exchange's functions are not Scheduled Execution's.
    flags = [ctypes.c_bool() for _ in range(3)]
    last = ctypes.c_double()
    assert status_of(c, "fmi3DoStep", ctypes.c_double(0.0), ctypes.c_double(H), ctypes.c_bool(True),
                     *[ctypes.byref(f) for f in flags], ctypes.byref(last)) == 3
    assert "not a function of this instance's interface (fmi3InstantiateScheduledExecution" in messages.last()
    c.freeInstance()


# --- adjoint derivatives ----------------------------------------------------------------------


STATES = ("body_displacement", "body_velocity", "wheel_displacement", "wheel_velocity", "coil_current")
DERIVATIVES = ("body_velocity", "body_acceleration", "wheel_velocity", "wheel_acceleration", "coil_current_rate")


def test_adjoint_derivatives_are_the_transposed_directional_ones(fmi3_dir, tmp_path):
    """Model Exchange plant: seed^T J from fmi3GetAdjointDerivative equals the directional
    derivatives' J, column by column, for the states and inputs; in Co-Simulation the same for
    the outputs with respect to the inputs."""
    m, vr, messages, _ = open_fmu(fmi3_dir, "VcmQuarterCar", FMU3Model, tmp_path, "me")
    initialise(m)
    m.updateDiscreteStates()
    m.enterContinuousTimeMode()
    m.setContinuousStates((ctypes.c_double * 5)(0.001, -0.02, 0.0005, 0.03, 0.4), 5)
    m.setFloat64([vr["voltage"], vr["road_height"]], [3.0, 0.002])
    unknowns = [vr[n] for n in DERIVATIVES]
    knowns = [vr[n] for n in STATES] + [vr["voltage"], vr["road_height"]]
    unit = lambda n, i: [1.0 if j == i else 0.0 for j in range(n)]
    columns = [m.getDirectionalDerivative(unknowns, knowns, unit(7, k)) for k in range(7)]
    rows = [m.getAdjointDerivative(unknowns, knowns, unit(5, i), nSensitivity=7) for i in range(5)]
    assert rows == [[columns[k][i] for k in range(7)] for i in range(5)]
    assert sum(abs(v) for row in rows for v in row) > 1.0
    # A general seed is the weighted sum of the rows.
    seed = [0.3, -1.0, 2.0, 0.5, -0.25]
    combined = m.getAdjointDerivative(unknowns, knowns, seed, nSensitivity=7)
    assert combined == pytest.approx([sum(s * row[k] for s, row in zip(seed, rows)) for k in range(7)], rel=1e-14)
    # A sensitivity of the wrong length is refused and says which.
    assert status_of(m, "fmi3GetAdjointDerivative", (ctypes.c_uint * 5)(*unknowns), ctypes.c_size_t(5),
                     (ctypes.c_uint * 7)(*knowns), ctypes.c_size_t(7), (ctypes.c_double * 5)(*seed),
                     ctypes.c_size_t(5), (ctypes.c_double * 5)(), ctypes.c_size_t(5)) == 3
    assert "sensitivity has 5 elements, but this model has 7" in messages.last(), messages.seen
    m.freeInstance()

    s, vr, _, md = open_fmu(fmi3_dir, "VcmQuarterCar", FMU3Slave, tmp_path, "cs")
    initialise(s)
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    inputs = [vr["voltage"], vr["road_height"]]
    columns = [s.getDirectionalDerivative(outputs, inputs, unit(2, k)) for k in range(2)]
    rows = [s.getAdjointDerivative(outputs, inputs, unit(len(outputs), i), nSensitivity=2)
            for i in range(len(outputs))]
    assert rows == [[columns[k][i] for k in range(2)] for i in range(len(outputs))]
    s.freeInstance()


def test_the_controllers_declare_no_derivatives(fmi3_dir):
    for name in CONTROLLERS:
        md = read_model_description(str(fmi3_dir / f"{name}.fmu"))
        assert not md.coSimulation.providesAdjointDerivatives
        assert md.coSimulation.hasEventMode and md.scheduledExecution is None
        assert read_model_description(str(fmi3_dir / "scheduled" / f"{name}.fmu")).scheduledExecution is not None
    md = read_model_description(str(fmi3_dir / "VcmQuarterCar.fmu"))
    assert md.modelExchange.providesAdjointDerivatives and md.coSimulation.providesAdjointDerivatives
    assert md.scheduledExecution is None
