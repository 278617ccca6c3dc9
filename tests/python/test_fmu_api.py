"""The FMUs through fmpy's low-level FMI 2.0 API (`fmpy.fmi2.FMU2Slave`): the calling sequence,
the controllers' first samples against an independent Python transcription of MODEL.md, error
statuses with their logged messages, several instances per process, reset, and the sampling
semantics under drifting communication points.

fmpy 0.3.32 raises `fmpy.fmi1.FMICallException` (with `.status`) for any status above
fmi2Warning, and `Exception("Failed to instantiate model")` when fmi2Instantiate returns NULL.
The FMU calls its logger with a "%s" format, so the callbacks go through fmpy's native
`addLoggerProxy`, which formats the variadic message before calling Python. That proxy keeps a
single process-wide target, so this module owns one callbacks struct and one message list.
"""
import ctypes
import math
from dataclasses import dataclass
from pathlib import Path

import fmpy
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Error,
    fmi2OK,
)
from fmpy.logging import addLoggerProxy

FMUS = ("AdrcController", "PidController", "VcmQuarterCar", "RoadProfile")
CONTROLLERS = ("AdrcController", "PidController")
H = 0.001  # default controller sample time [s]
ENVIRONMENT = 0xC0FFEE  # componentEnvironment the FMU must hand back to the logger


@dataclass
class Message:
    environment: int | None
    instance: str
    status: int
    category: str
    text: str


MESSAGES: list[Message] = []


def _log(environment, instance_name, status, category, message):
    MESSAGES.append(
        Message(
            environment,
            instance_name.decode() if instance_name else "",
            status,
            category.decode() if category else "",
            message.decode() if message else "",
        )
    )


_LOGGER = fmi2CallbackLoggerTYPE(_log)  # kept alive for the whole process
CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = _LOGGER
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
CALLBACKS.componentEnvironment = ctypes.c_void_p(ENVIRONMENT)
addLoggerProxy(ctypes.byref(CALLBACKS))


@pytest.fixture(autouse=True)
def clear_messages():
    MESSAGES.clear()
    yield


@dataclass
class Unzipped:
    name: str
    directory: str
    md: object
    vr: dict

    def slave(self, instance_name=None, guid=None) -> FMU2Slave:
        return FMU2Slave(
            guid=guid or self.md.guid,
            unzipDirectory=self.directory,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name or self.name,
        )


@pytest.fixture(scope="session")
def unzipped(fmu_dir, tmp_path_factory):
    out = {}
    for name in FMUS:
        path = Path(fmu_dir) / f"{name}.fmu"
        directory = extract(str(path), unzipdir=str(tmp_path_factory.mktemp(name)))
        md = read_model_description(str(path))
        out[name] = Unzipped(name, directory, md, {v.name: v.valueReference for v in md.modelVariables})
    return out


def errors(instance=None):
    return [m for m in MESSAGES if m.status == fmi2Error and (instance is None or m.instance == instance)]


def start(u: Unzipped, instance_name=None, reals=None, integers=None, booleans=None, start_time=0.0, logging_on=False):
    """Instantiates a co-simulation slave and initialises it (see `initialise`)."""
    return initialise(u.slave(instance_name), u, reals, integers, booleans, start_time, logging_on)


def initialise(fmu, u, reals=None, integers=None, booleans=None, start_time=0.0, logging_on=False):
    """Instantiates `fmu` (an fmpy FMU2Slave or FMU2Model of `u`) with the tests' callbacks and
    initialises it, setting the given parameters/inputs in Initialization Mode: it ends in Step
    Complete (Co-Simulation) or Event Mode (Model Exchange)."""
    fmu.instantiate(callbacks=CALLBACKS, loggingOn=logging_on)
    fmu.setupExperiment(startTime=start_time)
    fmu.enterInitializationMode()
    for name, value in (reals or {}).items():
        fmu.setReal([u.vr[name]], [value])
    for name, value in (integers or {}).items():
        fmu.setInteger([u.vr[name]], [value])
    for name, value in (booleans or {}).items():
        fmu.setBoolean([u.vr[name]], [value])
    fmu.exitInitializationMode()
    return fmu


def instantiated(u: Unzipped):
    """A co-simulation slave of `u` instantiated with the tests' callbacks: in state Instantiated."""
    fmu = u.slave()
    fmu.instantiate(callbacks=CALLBACKS)
    return fmu


def initialising(u: Unzipped, start_time=0.0, stop_time=None):
    """A co-simulation slave of `u` in Initialization Mode, its experiment from `start_time` (to
    `stop_time`, where given)."""
    fmu = instantiated(u)
    fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
    fmu.enterInitializationMode()
    return fmu


def stop(fmu):
    fmu.terminate()
    fmu.freeInstance()


def expect_error(call, *args, text: str, instance: str):
    """The call raises FMICallException with fmi2Error and logs `text` for `instance`."""
    MESSAGES.clear()
    with pytest.raises(FMICallException) as raised:
        call(*args)
    assert raised.value.status == fmi2Error, raised.value
    logged = errors(instance)
    assert logged, f"no fmi2Error message logged for {instance}; messages: {MESSAGES}"
    assert any(text in m.text for m in logged), [m.text for m in logged]
    assert all(m.category == "logStatusError" and m.environment == ENVIRONMENT for m in logged), logged


def expect_refused_for_the_first(u: Unzipped, chosen, method: str, *values):
    """In Step Complete, `method` on the first variable `chosen` picks is refused with its name."""
    variable = next(v for v in u.md.modelVariables if chosen(v))
    fmu = start(u)
    expect_error(getattr(fmu, method), [variable.valueReference], *values, text=variable.name, instance=u.name)
    stop(fmu)


# --- an independent transcription of MODEL.md's controllers ----------------------------------


def sign(x):
    return (x > 0) - (x < 0)


def fal(e, a, d):
    return e / d ** (1 - a) if abs(e) <= d else abs(e) ** a * sign(e)


def fhan(x1, x2, r, h0):
    d = r * h0
    d0 = h0 * d
    y = x1 + h0 * x2
    a0 = math.sqrt(d * d + 8 * r * abs(y))
    a = x2 + (a0 - d) / 2 * sign(y) if abs(y) > d0 else x2 + y / h0
    return -r * sign(a) if abs(a) > d else -r * a / d


class HanAdrc:
    """MODEL.md's ADRC with Table 3 and our defaults; all states start at zero."""

    def __init__(self, h=H):
        self.h = h
        self.r0, self.h0, self.delta, self.alpha1, self.alpha2, self.b = 10.0, 0.005, 0.005, 0.5, 0.25, 0.4
        self.beta01, self.beta02, self.beta03 = 1 / h, 1 / (1.6 * h**1.5), 1 / (8.6 * h**2.2)
        self.alpha11, self.alpha12, self.delta1, self.beta11, self.beta12, self.b0 = 0.75, 1.5, 0.005, 500.0, 1500.0, 0.4
        self.v1 = self.v2 = self.z1 = self.z2 = self.z3 = self.u = 0.0

    def step(self, v0, y):
        h = self.h
        fh = fhan(self.v1 - v0, self.v2, self.r0, self.h0)
        self.v1, self.v2 = self.v1 + h * self.v2, self.v2 + h * fh
        e = self.z1 - y
        fe, fe1 = fal(e, self.alpha1, self.delta), fal(e, self.alpha2, self.delta)
        z1, z2, z3 = self.z1, self.z2, self.z3
        self.z1 = z1 + h * (z2 - self.beta01 * e)
        self.z2 = z2 + h * (z3 - self.beta02 * fe + self.b * self.u)
        self.z3 = z3 + h * (-self.beta03 * fe1)
        e1, e2 = self.v1 - self.z1, self.v2 - self.z2
        u0 = self.beta11 * fal(e1, self.alpha11, self.delta1) + self.beta12 * fal(e2, self.alpha12, self.delta1)
        self.u = (u0 - self.z3) / self.b0
        return self.u


ESO_GAINS = ("beta01", "beta02", "beta03")


def used_eso_gains(u, fmu):
    return dict(zip(ESO_GAINS, fmu.getReal([u.vr[f"{name}_used"] for name in ESO_GAINS])))


def test_adrc_defaults_are_table_3(unzipped):
    u = unzipped["AdrcController"]
    starts = {v.name: float(v.start) for v in u.md.modelVariables if v.type == "Real" and v.start is not None}
    ref = HanAdrc()
    for name in ("r0", "h0", "delta", "alpha1", "alpha2", "b"):
        assert starts[name] == pytest.approx(getattr(ref, name), rel=1e-15), name
    for name in ("alpha11", "alpha12", "delta1", "beta11", "beta12", "b0"):
        assert starts[name] == getattr(ref, name), name
    assert starts["sample_time"] == H
    # The ESO gains start at 0, "automatic": Han's rule for sample_time ...
    assert all(starts[name] == 0.0 for name in ESO_GAINS), starts
    # ... reported as calculated parameters (no start value), in Initialization Mode and after.
    used = {v.name: v for v in u.md.modelVariables if v.name.endswith("_used")}
    assert sorted(used) == ["beta01_used", "beta02_used", "beta03_used"]
    assert all(v.causality == "calculatedParameter" and v.start is None for v in used.values())
    fmu = initialising(u)
    in_initialization = used_eso_gains(u, fmu)
    fmu.exitInitializationMode()
    after = used_eso_gains(u, fmu)
    stop(fmu)
    assert in_initialization == after
    for name in ESO_GAINS:
        assert after[name] == pytest.approx(getattr(ref, name), rel=1e-15), name


@pytest.mark.parametrize("h", [0.0005, 0.002])
def test_adrc_sample_time_alone_gives_hans_rule_for_it(unzipped, h):
    """Only sample_time set: the ESO gains follow it, and the samples are the transcription's at h."""
    u = unzipped["AdrcController"]
    fmu = start(u, reals={"sample_time": h})
    ref = HanAdrc(h)
    for name, value in used_eso_gains(u, fmu).items():
        assert value == pytest.approx(getattr(ref, name), rel=1e-15), name
    for k in range(50):
        y = 0.004 * math.sin(0.3 * k)
        fmu.setReal([u.vr["reference"], u.vr["measured_displacement"]], [0.02, y])
        fmu.doStep(k * h, h)
        assert fmu.getReal([u.vr["voltage"]])[0] == pytest.approx(ref.step(0.02, y), rel=1e-9, abs=1e-9), k
    stop(fmu)


def test_adrc_explicit_eso_gain_is_used_as_given(unzipped):
    """beta01 > 0 is used as given, the other gains stay automatic; the first ESO update shows it
    (z1 = h*beta01*y feeds the NLSEF through e1 = v1 - z1)."""
    u = unzipped["AdrcController"]
    inputs = [u.vr["reference"], u.vr["measured_displacement"]]
    runs = {}
    for beta01 in (0.0, 800.0):
        fmu = start(u, f"beta01={beta01}", reals={"beta01": beta01})
        used = used_eso_gains(u, fmu)
        fmu.setReal(inputs, [0.02, 0.001])
        fmu.doStep(0.0, H)
        runs[beta01] = (used, fmu.getReal([u.vr["voltage"]])[0])
        stop(fmu)
    default = HanAdrc()
    given = HanAdrc()
    given.beta01 = 800.0
    assert runs[800.0][0] == {"beta01": 800.0, "beta02": runs[0.0][0]["beta02"], "beta03": runs[0.0][0]["beta03"]}
    assert runs[0.0][0]["beta01"] == pytest.approx(1 / H, rel=1e-15)
    assert runs[0.0][1] == pytest.approx(default.step(0.02, 0.001), rel=1e-12)
    assert runs[800.0][1] == pytest.approx(given.step(0.02, 0.001), rel=1e-12)
    assert abs(runs[800.0][1] - runs[0.0][1]) > 0.5  # volts (0.94 V of 590 V): far above rounding


def test_adrc_first_sample_is_hans_adrc(unzipped):
    u = unzipped["AdrcController"]
    fmu = start(u)
    assert fmu.getReal([u.vr["voltage"]]) == [0.0]  # no sample taken before the first doStep
    fmu.setReal([u.vr["reference"], u.vr["measured_displacement"]], [0.02, 0.0])
    fmu.doStep(0.0, H)
    voltage, z3, v1 = fmu.getReal([u.vr["voltage"], u.vr["disturbance_estimate"], u.vr["tracked_reference"]])
    ref = HanAdrc()
    expected = ref.step(0.02, 0.0)
    # By hand: fhan(-0.02, 0, 10, 0.005) = 10, so v2 = 0.01 and u = 1500*0.01^1.5/0.4.
    assert expected == pytest.approx(3.75, rel=1e-12)
    assert voltage == pytest.approx(expected, rel=1e-12, abs=1e-12)
    assert z3 == 0.0 and v1 == 0.0
    stop(fmu)


def test_adrc_open_loop_samples_match_the_transcription(unzipped):
    """50 samples with a moving measurement: the ESO and the fal branches all come into play."""
    u = unzipped["AdrcController"]
    fmu = start(u)
    ref = HanAdrc()
    for k in range(50):
        y = 0.004 * math.sin(0.3 * k)
        fmu.setReal([u.vr["reference"], u.vr["measured_displacement"]], [0.02, y])
        fmu.doStep(k * H, H)
        expected = ref.step(0.02, y)
        voltage, z3, v1 = fmu.getReal([u.vr["voltage"], u.vr["disturbance_estimate"], u.vr["tracked_reference"]])
        assert voltage == pytest.approx(expected, rel=1e-9, abs=1e-9), k
        assert z3 == pytest.approx(ref.z3, rel=1e-9, abs=1e-9), k
        assert v1 == pytest.approx(ref.v1, rel=1e-12, abs=1e-15), k
    stop(fmu)


def test_pid_first_samples(unzipped):
    u = unzipped["PidController"]
    fmu = start(u)
    fmu.setReal([u.vr["reference"], u.vr["measured_displacement"]], [0.02, 0.0])
    fmu.doStep(0.0, H)
    # Kp e + Ki sum(e) + Kd (e - e_-1), e_-1 = 0: the derivative kick.
    assert fmu.getReal([u.vr["voltage"]])[0] == pytest.approx(2000 * 0.02 + 10 * 0.02 + 60000 * 0.02, rel=1e-14)
    assert fmu.getReal([u.vr["voltage"]])[0] == pytest.approx(1240.2, rel=1e-14)
    fmu.doStep(H, H)
    assert fmu.getReal([u.vr["voltage"]])[0] == pytest.approx(2000 * 0.02 + 10 * 0.04, rel=1e-14)
    fmu.setReal([u.vr["measured_displacement"]], [0.01])
    fmu.doStep(2 * H, H)
    assert fmu.getReal([u.vr["voltage"]])[0] == pytest.approx(2000 * 0.01 + 10 * 0.05 + 60000 * (0.01 - 0.02), rel=1e-12)
    stop(fmu)


@pytest.mark.parametrize("h", [0.0005, 0.002])
def test_pid_gains_are_continuous_and_scaled_to_the_sample_time(unzipped, h):
    """ki = integral_gain*h and kd = derivative_gain/h: the same continuous controller at any h."""
    u = unzipped["PidController"]
    starts = {v.name: v.start for v in u.md.modelVariables}
    assert (starts["kp"], starts["integral_gain"], starts["derivative_gain"]) == ("2000", "10000", "60")
    assert "ki" not in u.vr and "kd" not in u.vr  # the per-sample names are gone: old scripts fail loudly
    fmu = start(u, reals={"sample_time": h})
    ki, kd = 1e4 * h, 60 / h
    fmu.setReal([u.vr["reference"], u.vr["measured_displacement"]], [0.02, 0.0])
    fmu.doStep(0.0, h)
    assert fmu.getReal([u.vr["voltage"]])[0] == pytest.approx(2000 * 0.02 + ki * 0.02 + kd * 0.02, rel=1e-14)
    fmu.setReal([u.vr["measured_displacement"]], [0.01])
    fmu.doStep(h, h)
    assert fmu.getReal([u.vr["voltage"]])[0] == pytest.approx(2000 * 0.01 + ki * 0.03 + kd * (0.01 - 0.02), rel=1e-12)
    stop(fmu)


def test_old_per_sample_gain_names_are_refused(fmu_dir):
    with pytest.raises(Exception, match="ki"):
        fmpy.simulate_fmu(str(Path(fmu_dir) / "PidController.fmu"), stop_time=0.01, start_values={"ki": 10.0})


def test_pid_voltage_limit(unzipped):
    u = unzipped["PidController"]
    fmu = start(u, booleans={"limit_voltage": True}, reals={"voltage_limit": 24.0})
    fmu.setReal([u.vr["reference"]], [0.02])
    fmu.doStep(0.0, H)
    assert fmu.getReal([u.vr["voltage"]]) == [24.0]
    stop(fmu)


# --- sampling semantics ----------------------------------------------------------------------


@pytest.mark.parametrize("name", CONTROLLERS)
def test_long_step_runs_every_sample_and_short_steps_hold(unzipped, name):
    """doStep(t, H) runs every instant k*h in [t, t+H) with the inputs set before the call."""
    u = unzipped[name]
    inputs = [u.vr["reference"], u.vr["measured_displacement"]]
    fine = start(u, "fine")
    fine.setReal(inputs, [0.02, 0.001])
    fine_out = []
    for k in range(10):
        fine.doStep(k * H, H)
        fine_out.append(fine.getReal([u.vr["voltage"]])[0])
    coarse = start(u, "coarse")
    coarse.setReal(inputs, [0.02, 0.001])
    coarse.doStep(0.0, 5 * H)
    assert coarse.getReal([u.vr["voltage"]])[0] == fine_out[4]
    coarse.doStep(5 * H, 5 * H)
    assert coarse.getReal([u.vr["voltage"]])[0] == fine_out[9]
    half = start(u, "half")
    half.setReal(inputs, [0.02, 0.001])
    for k in range(20):
        half.doStep(k * H / 2, H / 2)
        # The instant k*h lies in the first half step of each period; the second holds it.
        assert half.getReal([u.vr["voltage"]])[0] == fine_out[k // 2], k
    for fmu in (fine, coarse, half):
        stop(fmu)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_drifting_communication_points_and_a_tiny_last_step(unzipped, name):
    """An OMSimulator-like master: points k*h + ~1e-13 s, the last 1e-13 s short of 1 s, then a
    1e-13 s step. Exactly one sample per sample time: the outputs equal a clean run's."""
    u = unzipped[name]
    inputs, out = [u.vr["reference"], u.vr["measured_displacement"]], [u.vr["voltage"]]

    def measurement(k):
        return 0.003 * math.sin(0.05 * k)

    clean = start(u, "clean")
    clean_out = []
    for k in range(1000):
        clean.setReal(inputs, [0.02, measurement(k)])
        clean.doStep(k * H, H)
        clean_out.append(clean.getReal(out)[0])
    stop(clean)
    assert len(set(clean_out)) > 990  # the command changes at (nearly) every sample

    points = [k * H + 1e-13 * math.sin(k) for k in range(1000)] + [1.0 - 1e-13, 1.0]
    drift = start(u, "drift")
    drift_out = []
    for k, (t0, t1) in enumerate(zip(points, points[1:])):
        drift.setReal(inputs, [0.02, measurement(min(k, 999))])
        drift.doStep(t0, t1 - t0)
        drift_out.append(drift.getReal(out)[0])
    assert drift_out[:1000] == clean_out
    assert drift_out[1000] == clean_out[999]  # [1 - 1e-13, 1) holds no new sample instant
    # The next regular step takes the sample at t = 1 s.
    drift.doStep(1.0, H)
    assert drift.getReal(out)[0] != clean_out[999]
    assert errors() == []
    stop(drift)


def test_plant_accepts_drifting_and_tiny_steps(unzipped):
    u = unzipped["VcmQuarterCar"]
    outs = [u.vr["body_displacement"], u.vr["wheel_displacement"], u.vr["coil_current"]]
    clean = start(u, "clean", reals={"voltage": 3.0})
    for k in range(1000):
        clean.doStep(k * H, H)
    ref = clean.getReal(outs)
    stop(clean)
    points = [k * H + 1e-13 * math.sin(k) for k in range(1000)] + [1.0 - 1e-13, 1.0]
    drift = start(u, "drift", reals={"voltage": 3.0})
    for t0, t1 in zip(points, points[1:]):
        drift.doStep(t0, t1 - t0)
    got = drift.getReal(outs)
    for a, b in zip(got, ref):
        assert math.isfinite(a) and a == pytest.approx(b, rel=1e-9, abs=1e-15)
    stop(drift)


def test_plant_step_is_exact_for_any_step_size(unzipped):
    """Inputs held over the step: one 10 ms step equals ten 1 ms steps (matrix exponential)."""
    u = unzipped["VcmQuarterCar"]
    outs = [u.vr[n] for n in ("body_displacement", "body_velocity", "wheel_displacement", "wheel_velocity", "coil_current")]
    fine = start(u, "fine", reals={"voltage": 5.0, "road_height": 0.01})
    for k in range(100):
        fine.doStep(k * H, H)
    coarse = start(u, "coarse", reals={"voltage": 5.0, "road_height": 0.01})
    for k in range(10):
        coarse.doStep(k * 10 * H, 10 * H)
    a, b = fine.getReal(outs), coarse.getReal(outs)
    for x, y in zip(a, b):
        assert x == pytest.approx(y, rel=1e-8, abs=1e-12)
    stop(fine)
    stop(coarse)


def test_plant_direct_feedthrough_is_the_road_into_tyre_deflection_and_wheel_acceleration(unzipped):
    """The road height feeds through into xr - xw and into xw'' (the tyre force Kt*(xr - xw) acts
    on the wheel at once); the voltage acts on the motion through the coil's current, a state, and
    feeds through only into driver_voltage, the voltage the driver applies (the command, off the
    current limit). The declared dependencies say the same: inputs appear only there (states are
    knowns too, for Model Exchange)."""
    u = unzipped["VcmQuarterCar"]
    fmu = initialising(u)
    fmu.setReal([u.vr["road_height"], u.vr["voltage"]], [0.01, 2.0])
    outputs = [v.name for v in u.md.modelVariables if v.causality == "output"]
    values = dict(zip(outputs, fmu.getReal([u.vr[n] for n in outputs])))
    assert values.pop("tire_deflection") == 0.01  # xr - xw with xw = 0
    kt, mw = 48000.0, 1.6
    assert values.pop("wheel_acceleration") == pytest.approx(kt / mw * 0.01, rel=1e-15)
    assert values.pop("driver_voltage") == 2.0
    assert all(v == 0.0 for v in values.values()), values
    inputs = {"voltage", "road_height"}
    by_output = {o.variable.name: [d.name for d in o.dependencies if d.name in inputs] for o in u.md.outputs}
    assert by_output["tire_deflection"] == ["road_height"]
    assert by_output["wheel_acceleration"] == ["road_height"]
    assert by_output["driver_voltage"] == ["voltage"]
    # While body and wheel stick, the force that holds them takes the tyre's share at once.
    assert by_output["friction_force"] == ["road_height"]
    feedthrough = ("tire_deflection", "wheel_acceleration", "driver_voltage", "friction_force")
    assert all(d == [] for n, d in by_output.items() if n not in feedthrough), by_output
    fmu.exitInitializationMode()
    stop(fmu)


def test_paper_back_emf_sign_changes_the_response(unzipped):
    u = unzipped["VcmQuarterCar"]
    runs = {}
    for paper in (False, True):
        fmu = start(u, f"paper{paper}", booleans={"paper_back_emf_sign": paper}, reals={"road_height": 0.01})
        for k in range(200):
            fmu.doStep(k * H, H)
        runs[paper] = fmu.getReal([u.vr["coil_current"]])[0]
        stop(fmu)
    # Road step with a shorted coil: the back-EMF drives a current whose sign follows the convention.
    assert runs[False] != 0.0 and runs[True] != 0.0
    assert math.copysign(1, runs[False]) != math.copysign(1, runs[True])


def test_road_height_in_initialization_mode_is_the_start_value(unzipped):
    """road_height is an InitialUnknown (initial="calculated"): in Initialization Mode fmi2GetReal
    must return xr(startTime) for the parameters set (FMI 2.0.4 §4.2.4, §2.2.8 InitialUnknowns)."""
    u = unzipped["RoadProfile"]
    fmu = initialising(u, start_time=0.3)
    fmu.setInteger([u.vr["profile"]], [2])
    in_init = fmu.getReal([u.vr["road_height"]])[0]
    fmu.exitInitializationMode()
    after = fmu.getReal([u.vr["road_height"]])[0]
    stop(fmu)
    assert after == pytest.approx(0.005 * (1 - math.cos(2 * math.pi * 50 / 60 * 0.3)), rel=1e-12)
    assert in_init == after


def test_start_time_shifts_the_sample_instants(unzipped):
    u = unzipped["AdrcController"]
    fmu = start(u, start_time=0.5)
    fmu.setReal([u.vr["reference"]], [0.02])
    expect_error(fmu.doStep, 0.0, H, text="does not match", instance="AdrcController")
    fmu.doStep(0.5, H)
    assert fmu.getReal([u.vr["voltage"]])[0] == pytest.approx(3.75, rel=1e-12)
    assert fmu.getRealStatus(2) == pytest.approx(0.5 + H)  # fmi2LastSuccessfulTime
    stop(fmu)


# --- errors: fmi2Error with a logged message -------------------------------------------------


@pytest.mark.parametrize("name", FMUS)
def test_do_step_before_initialisation_is_an_illegal_call(unzipped, name):
    u = unzipped[name]
    fmu = instantiated(u)
    expect_error(fmu.doStep, 0.0, H, text="fmi2DoStep: Illegal call sequence (state Instantiated).", instance=name)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    expect_error(fmu.doStep, 0.0, H, text="Illegal call sequence", instance=name)
    expect_error(fmu.setupExperiment, None, 0.0, None, text="Illegal call sequence", instance=name)
    fmu.exitInitializationMode()
    expect_error(fmu.exitInitializationMode, text="Illegal call sequence", instance=name)
    fmu.doStep(0.0, H)  # the rejected calls changed nothing
    fmu.terminate()
    expect_error(fmu.doStep, H, H, text="Illegal call sequence", instance=name)
    fmu.freeInstance()


@pytest.mark.parametrize("name", FMUS)
def test_unknown_value_reference(unzipped, name):
    u = unzipped[name]
    fmu = start(u)
    expect_error(fmu.getReal, [999], text="value reference 999", instance=name)
    expect_error(fmu.setReal, [999], [1.0], text="value reference 999", instance=name)
    expect_error(fmu.getInteger, [999], text="value reference 999", instance=name)
    expect_error(fmu.getBoolean, [999], text="value reference 999", instance=name)
    fmu.doStep(0.0, H)  # still usable
    stop(fmu)


@pytest.mark.parametrize("name", FMUS)
def test_wrong_type_for_a_value_reference(unzipped, name):
    expect_refused_for_the_first(unzipped[name], lambda v: v.type == "Real", "getInteger")


@pytest.mark.parametrize(
    "name,input_name",
    [("AdrcController", "reference"), ("PidController", "measured_displacement"), ("VcmQuarterCar", "voltage")],
)
def test_non_finite_input_is_rejected_and_changes_nothing(unzipped, name, input_name):
    u = unzipped[name]
    fmu = start(u)
    fmu.setReal([u.vr[input_name]], [0.001])
    for bad in (math.nan, math.inf):
        expect_error(fmu.setReal, [u.vr[input_name]], [bad], text=input_name, instance=name)
    # Validated before any write: a bad value later in the array changes no earlier variable.
    other = next(v.name for v in u.md.modelVariables if v.causality == "input" and v.name != input_name)
    expect_error(fmu.setReal, [u.vr[other], u.vr[input_name]], [0.5, math.nan], text=input_name, instance=name)
    fmu.doStep(0.0, H)
    assert fmu.getReal([u.vr[input_name], u.vr[other]]) == [0.001, 0.0]
    stop(fmu)


@pytest.mark.parametrize(
    "name,parameter,value,setter",
    [
        ("AdrcController", "beta11", 1500.0, "setReal"),
        ("PidController", "kp", 1000.0, "setReal"),
        ("VcmQuarterCar", "body_mass", 6.0, "setReal"),
        ("RoadProfile", "profile", 2, "setInteger"),
        ("AdrcController", "limit_voltage", True, "setBoolean"),
    ],
)
def test_fixed_parameter_cannot_be_set_after_initialisation(unzipped, name, parameter, value, setter):
    u = unzipped[name]
    fmu = start(u)
    expect_error(getattr(fmu, setter), [u.vr[parameter]], [value], text=parameter, instance=name)
    assert "cannot be set" in errors(name)[-1].text
    fmu.doStep(0.0, H)
    stop(fmu)


@pytest.mark.parametrize("name", FMUS)
def test_output_cannot_be_set(unzipped, name):
    expect_refused_for_the_first(unzipped[name], lambda v: v.causality == "output", "setReal", [1.0])


def test_calculated_parameter_cannot_be_set(unzipped):
    u = unzipped["AdrcController"]
    fmu = initialising(u)
    expect_error(fmu.setReal, [u.vr["beta01_used"]], [500.0], text="beta01_used", instance="AdrcController")
    fmu.exitInitializationMode()
    assert fmu.getReal([u.vr["beta01_used"]])[0] == pytest.approx(1 / H, rel=1e-15)
    stop(fmu)


@pytest.mark.parametrize("name", FMUS)
def test_do_step_time_arguments(unzipped, name):
    u = unzipped[name]
    fmu = start(u)
    fmu.doStep(0.0, H)
    expect_error(fmu.doStep, 0.5, H, text="does not match", instance=name)
    expect_error(fmu.doStep, 0.0, H, text="does not match", instance=name)  # a repeated step
    expect_error(fmu.doStep, H, 0.0, text="communicationStepSize", instance=name)
    expect_error(fmu.doStep, H, -H, text="communicationStepSize", instance=name)
    expect_error(fmu.doStep, H, math.nan, text="communicationStepSize", instance=name)
    expect_error(fmu.doStep, H, math.inf, text="communicationStepSize", instance=name)
    fmu.doStep(H, H)  # the rejected steps changed nothing
    assert fmu.getRealStatus(2) == pytest.approx(2 * H)  # fmi2LastSuccessfulTime
    stop(fmu)


@pytest.mark.parametrize("name", FMUS)
def test_step_past_defined_stop_time(unzipped, name):
    u = unzipped[name]
    fmu = initialising(u, stop_time=2 * H)
    fmu.exitInitializationMode()
    fmu.doStep(0.0, H)
    fmu.doStep(H, H)
    expect_error(fmu.doStep, 2 * H, H, text="stopTime", instance=name)
    stop(fmu)


@pytest.mark.parametrize(
    "name,parameter,value,setter",
    [
        ("RoadProfile", "bump_frequency", -1.0, "setReal"),
        ("AdrcController", "delta", 0.0, "setReal"),
        ("AdrcController", "sample_time", -0.001, "setReal"),
        ("AdrcController", "beta01", -1.0, "setReal"),
        ("AdrcController", "beta03", -1.0, "setReal"),
        ("PidController", "sample_time", 0.0, "setReal"),
        ("PidController", "integral_gain", -1.0, "setReal"),
        ("PidController", "derivative_gain", -60.0, "setReal"),
        ("PidController", "voltage_limit", -1.0, "setReal"),
        ("VcmQuarterCar", "body_mass", -1.0, "setReal"),
        ("VcmQuarterCar", "coil_inductance", 0.0, "setReal"),
        ("RoadProfile", "vehicle_speed", -1.0, "setReal"),
        # road_class, seed, harmonics and profile outside their declared min/max are refused
        # at the set already (test_fmi3.py::test_declared_bounds_hold_whatever_the_profile).
    ],
)
def test_invalid_parameter_is_rejected_at_exit_initialisation(unzipped, name, parameter, value, setter):
    u = unzipped[name]
    fmu = initialising(u)
    if parameter == "vehicle_speed":
        fmu.setInteger([u.vr["profile"]], [3])  # validated only when the random road is selected
    getattr(fmu, setter)([u.vr[parameter]], [value])
    expect_error(fmu.exitInitializationMode, text=f"parameter {parameter} = ", instance=name)
    assert "fmi2ExitInitializationMode" in errors(name)[-1].text
    # The model failed: the instance is in state Error until reset.
    expect_error(fmu.doStep, 0.0, H, text="Illegal call sequence", instance=name)
    assert fmu.reset() == fmi2OK
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()  # start values again: valid
    fmu.doStep(0.0, H)
    stop(fmu)


@pytest.mark.parametrize("name", FMUS)
def test_wrong_guid_fails_instantiate_with_a_message(unzipped, name):
    u = unzipped[name]
    fmu = u.slave(guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate model"):
        fmu.instantiate(callbacks=CALLBACKS)
    assert fmu.component is None
    logged = errors(name)
    assert logged and "Wrong GUID" in logged[-1].text and u.md.guid in logged[-1].text, MESSAGES
    assert logged[-1].environment == ENVIRONMENT
    fmu.freeLibrary()


@pytest.mark.parametrize("name", FMUS)
def test_an_unknown_fmu_type_is_refused_with_a_message(unzipped, name):
    u = unzipped[name]
    fmu = u.slave()
    uri = Path(u.directory, "resources").as_uri().encode()
    component = fmu.fmi2Instantiate(name.encode(), 7, u.md.guid.encode(), uri, ctypes.byref(CALLBACKS), 0, 0)
    assert component is None
    assert errors(name) and "fmuType 7 is neither" in errors(name)[-1].text, MESSAGES
    for fmu_type in (0, 1):  # fmi2ModelExchange, fmi2CoSimulation
        component = fmu.fmi2Instantiate(name.encode(), fmu_type, u.md.guid.encode(), uri, ctypes.byref(CALLBACKS), 0, 0)
        assert component is not None
        fmu.fmi2FreeInstance(component)
    fmu.freeLibrary()


def test_unknown_log_category_is_an_error(unzipped):
    u = unzipped["PidController"]
    fmu = start(u)
    expect_error(fmu.setDebugLogging, True, ["noSuchCategory"], text="noSuchCategory", instance="PidController")
    fmu.setDebugLogging(True, ["logCalls"])
    MESSAGES.clear()
    fmu.doStep(0.0, H)
    calls = [m for m in MESSAGES if m.category == "logCalls"]
    assert calls and calls[0].text.startswith("fmi2DoStep(") and calls[0].status == fmi2OK
    stop(fmu)


def test_logger_gets_the_instance_name_and_environment(unzipped):
    u = unzipped["RoadProfile"]
    fmu = start(u, "road #1 %s %d", logging_on=True)  # '%' must come back verbatim
    fmu.doStep(0.0, H)
    assert MESSAGES, "loggingOn=True should log the calls"
    assert all(m.instance == "road #1 %s %d" and m.environment == ENVIRONMENT for m in MESSAGES), MESSAGES
    stop(fmu)


# --- several instances, reset ----------------------------------------------------------------

# A parameter per FMU that changes its response, and inputs that excite it.
VARIANT = {
    "AdrcController": ({"beta11": 1500.0}, {}),
    "PidController": ({"kp": 1000.0}, {}),
    "VcmQuarterCar": ({"body_mass": 10.0}, {}),
    "RoadProfile": ({}, {"profile": 2}),
}
INPUTS = {
    "AdrcController": lambda k: {"reference": 0.02, "measured_displacement": 0.005 * math.sin(0.02 * k)},
    "PidController": lambda k: {"reference": 0.02, "measured_displacement": 0.005 * math.sin(0.02 * k)},
    "VcmQuarterCar": lambda k: {"voltage": 2.0 * math.sin(0.01 * k), "road_height": 0.01 if k > 50 else 0.0},
    "RoadProfile": lambda k: {},
}


def outputs_of(u):
    return [v.valueReference for v in u.md.modelVariables if v.causality == "output"]


def step_once(u, fmu, k):
    inputs = INPUTS[u.name](k)
    if inputs:
        fmu.setReal([u.vr[n] for n in inputs], list(inputs.values()))
    fmu.doStep(k * H, H)
    return fmu.getReal(outputs_of(u))


@pytest.mark.parametrize("name", FMUS)
def test_two_instances_interleaved_do_not_interfere(unzipped, name):
    u = unzipped[name]
    n = 300
    solo = start(u, "solo")
    solo_run = [step_once(u, solo, k) for k in range(n)]
    stop(solo)

    reals, integers = VARIANT[name]
    a = start(u, "a")
    b = start(u, "b")
    c = start(u, "c", reals=reals, integers=integers)  # same FMU, another parameter value
    run_a, run_b, run_c = [], [], []
    for k in range(n):
        run_a.append(step_once(u, a, k))
        run_c.append(step_once(u, c, k))
        run_b.append(step_once(u, b, k))
    assert run_a == solo_run
    assert run_b == solo_run
    assert run_c != solo_run
    assert all(math.isfinite(x) for row in run_a + run_c for x in row)
    assert {m.instance for m in MESSAGES} <= {"solo", "a", "b", "c"}
    for fmu in (a, b, c):
        stop(fmu)


@pytest.mark.parametrize("name", FMUS)
def test_reset_returns_to_start_values_and_reruns_identically(unzipped, name):
    u = unzipped[name]
    reals, integers = VARIANT[name]
    starts = {v.name: v.start for v in u.md.modelVariables if v.start is not None}
    fmu = start(u)
    first = [step_once(u, fmu, k) for k in range(200)]
    fmu.terminate()
    assert fmu.reset() == fmi2OK

    # Change a parameter, run, and reset from step mode (without terminate).
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for p, v in reals.items():
        fmu.setReal([u.vr[p]], [v])
    for p, v in integers.items():
        fmu.setInteger([u.vr[p]], [v])
    fmu.exitInitializationMode()
    changed = [step_once(u, fmu, k) for k in range(200)]
    assert changed != first
    assert fmu.reset() == fmi2OK

    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    # Every parameter and input is back at its start value.
    for v in u.md.modelVariables:
        if v.causality not in ("parameter", "input"):
            continue
        if v.type == "Real":
            assert fmu.getReal([v.valueReference])[0] == float(starts[v.name]), v.name
        elif v.type == "Integer":
            assert fmu.getInteger([v.valueReference])[0] == int(starts[v.name]), v.name
        elif v.type == "Boolean":
            assert fmu.getBoolean([v.valueReference])[0] == (starts[v.name] in ("true", "1")), v.name
    fmu.exitInitializationMode()
    again = [step_once(u, fmu, k) for k in range(200)]
    assert again == first
    stop(fmu)


def test_controller_then_plant_closed_loop_settles_at_the_reference(unzipped):
    """Gauss-Seidel master, controller first, H = h: the paper's zero-delay loop. The PID step
    response settles at 20 mm with the overshoot of the native loop (README: 4.393 mm)."""
    ctrl_u, plant_u = unzipped["PidController"], unzipped["VcmQuarterCar"]
    ctrl, plant = start(ctrl_u), start(plant_u)
    peak, x = 0.0, 0.0
    for k in range(1000):
        ctrl.setReal([ctrl_u.vr["reference"], ctrl_u.vr["measured_displacement"]], [0.02, x])
        ctrl.doStep(k * H, H)
        plant.setReal([plant_u.vr["voltage"]], ctrl.getReal([ctrl_u.vr["voltage"]]))
        plant.doStep(k * H, H)
        x = plant.getReal([plant_u.vr["body_displacement"]])[0]
        peak = max(peak, x)
    assert x == pytest.approx(0.02, abs=2e-4)
    assert (peak - 0.02) * 1e3 == pytest.approx(4.393, abs=0.002)
    stop(ctrl)
    stop(plant)
