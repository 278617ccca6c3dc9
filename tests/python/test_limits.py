"""The plant FMU with the bench's limits on (current clamp, end-stops): against an independent
model written here from MODEL.md and the limits' documented semantics (RK4 at a fine step, each
switch located by bisection), in Co-Simulation (the FMU's exact steps with switches located
inside `fmi2DoStep`) and in Model Exchange (fmpy's CVode finding the switches through the event
indicators, FMI 2.0 and FMI 3.0); a body resting on a stop without chattering; the limits' FMU
state; and their parameters' errors.

The limits' semantics (`vcm_adrc::limits`): past a stop at a deflection d = xw - x of +-S/2 (the
compression stop at +S/2, the extension stop at -S/2) by a penetration p, a spring Kc and a
damper Cc act beside the suspension with the force Kc p + Cc p' for as long as p > 0 and that
force pushes (> 0); at |ia| = I the driver holds the current (ia' = 0) for as long as the
command would push it further (va - ve - Ra*I > 0 at +I). Friction between body and wheel
(on vr = x' - xw'): -Cf vr, and -Fc sign(vr) while sliding; at vr = 0 the two masses stick (one
acceleration, Kt (xr - xw) / (mb + mw)) while the force that holds them is at most Fs.
"""
import math
import struct

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model
from test_fmu_api import MESSAGES, errors, initialise, start, stop
from test_model_exchange import reals
from test_fmu_api import unzipped  # noqa: F401  (the fixture)

P = dict(mb=5.6, mw=1.6, ks=420.0, cs=40.0, kt=48000.0, la=4.2e-3, ra=5.9, kf=8.2, kb=8.2)  # Table 1
STATES = ("body_displacement", "body_velocity", "wheel_displacement", "wheel_velocity", "coil_current")
# The bench's stroke and the documented contact; a 3 A clamp so that the +-24 V command
# reaches it (24 V / 5.9 Ohm = 4.1 A: the bench's 10.6 A is out of the 24 V supply's reach).
LIMITS = dict(current_limit=3.0, motor_stroke=56.3e-3, stop_stiffness=1e5, stop_damping=150.0)
# Friction of a fifth of the motor's force at 24 V: its pulses make the masses slide,
# and they stick where the relative velocity turns with little force on them.
FRICTION = dict(friction_coulomb=6.0, friction_static=15.0, friction_viscous=2.0)
# The bench's 24 V bridge at 20 kHz, 200 counts per period and 2 us of dead time: a loss of
# 1.92 V against the current, which holds it at 0 after each pulse.
BRIDGE = dict(bridge_supply=24.0, pwm_frequency=20e3, pwm_steps=200, dead_time=2e-6)
H = 1e-3
T_END = 0.12


def voltage_at(k):
    """The command over communication interval k: +-24 V, 20 ms each."""
    return 24.0 if (k // 20) % 2 == 0 else -24.0


def road_at(k):
    """A 60 mm road step at 10 ms: the wheel hops into both stops."""
    return 0.06 if k >= 10 else 0.0


class Bench:
    """The independent model: MODEL.md's quarter car (energy-consistent back-EMF) with the stops,
    the clamp, friction and the H-bridge written out; mode = (contact: 0, +1 on the stop at +S/2
    (compression), -1 on the one at -S/2; drive: 0, +1 at +I, -1 at -I; slide: None without dry
    friction, "stuck", +1 with vr > 0, -1 with vr < 0; current: None without a dead time, 0 held
    at zero, +1 positive, -1 negative)."""

    def __init__(self, current_limit=0.0, motor_stroke=0.0, stop_stiffness=1e5, stop_damping=150.0,
                 friction_coulomb=0.0, friction_static=0.0, friction_viscous=0.0,
                 bridge_supply=0.0, pwm_frequency=20e3, pwm_steps=0, dead_time=0.0):
        self.i_max = current_limit if current_limit > 0 else math.inf
        self.half, self.kc, self.cc = 0.5 * motor_stroke, stop_stiffness, stop_damping
        self.fc, self.cf = friction_coulomb, friction_viscous
        self.fs = friction_static if friction_static > 0 else friction_coulomb
        self.dry = self.fs > 0
        self.vs, self.steps = bridge_supply, pwm_steps
        # Each of the bridge's two legs loses Vs td per PWM period to its dead times.
        self.band = 2 * bridge_supply * dead_time * pwm_frequency

    def start(self):
        """The mode at rest."""
        return (0, 0, "stuck" if self.dry else None, 0 if self.band > 0 else None)

    def bridge(self, va):
        """The bridge's average voltage for a command: clamped to the supply, the duty rounded
        to 1/N (halves away from 0, as Rust's round)."""
        if self.vs == 0:
            return va
        duty = min(1.0, max(-1.0, va / self.vs))
        if self.steps:
            duty = math.copysign(math.floor(abs(duty) * self.steps + 0.5), duty) / self.steps
        return self.vs * duty

    def coil_voltage(self, mode, va):
        """What drives the current: the bridge's voltage less the dead time's loss against it."""
        current = mode[3]
        return self.bridge(va) - (self.band * current if current else 0.0)

    def forces(self, s, mode):
        """The force on the body from everything but dry friction (its reaction on the wheel)."""
        x, v, xw, vw, ia = s
        contact = mode[0]
        d, dd = xw - x, vw - v
        stop = self.kc * (d - contact * self.half) + self.cc * dd if contact else 0.0
        return P["kf"] * ia + P["ks"] * d + P["cs"] * dd + stop + self.cf * dd

    def holding(self, s, mode, xr):
        """While stuck: the dry friction force on the body that gives it the common acceleration."""
        common = P["kt"] * (xr - s[2]) / (P["mb"] + P["mw"])
        return P["mb"] * common - self.forces(s, mode)

    def rhs(self, s, mode, va, xr):
        x, v, xw, vw, ia = s
        _, drive, slide, current = mode
        held = drive or current == 0
        dia = 0.0 if held else (self.coil_voltage(mode, va) - P["kb"] * (v - vw) - P["ra"] * ia) / P["la"]
        if slide == "stuck":
            common = P["kt"] * (xr - xw) / (P["mb"] + P["mw"])
            return (v, common, vw, common, dia)
        inner = self.forces(s, mode) - (self.fc * slide if slide else 0.0)
        return (v, inner / P["mb"], vw, (P["kt"] * (xr - xw) - inner) / P["mw"], dia)

    def inside(self, s, c):
        """How far inside the contact with stop c the state is, > 0 in contact: the smaller of
        the penetration and the pushing force (over Kc, in metres)."""
        if self.half == 0:
            return -math.inf
        x, v, xw, vw, _ = s
        penetration = c * (xw - x) - self.half
        push = c * (self.kc * (xw - x - c * self.half) + self.cc * (vw - v))
        return min(penetration, push / self.kc)

    def guards(self, s, mode, va, xr):
        """(value, mode entered when it reaches 0): every way out of `mode`."""
        x, v, xw, vw, ia = s
        contact, drive, slide, current = mode

        def to(i, value):
            return tuple(value if j == i else m for j, m in enumerate(mode))

        i_max, ve = self.i_max, P["kb"] * (v - vw)
        out = []
        if contact == 0:
            out += [(-self.inside(s, 1), to(0, 1)), (-self.inside(s, -1), to(0, -1))]
        else:
            out += [(self.inside(s, contact), to(0, 0))]
        if drive == 0:
            out += [(i_max - ia, to(1, 1)), (ia + i_max, to(1, -1))]
        else:
            out += [(drive * (self.coil_voltage(mode, va) - ve) - P["ra"] * i_max, to(1, 0))]
        if slide == "stuck":
            f = self.holding(s, mode, xr)
            out += [(self.fs + f, to(2, 1)), (self.fs - f, to(2, -1))]
        elif slide:
            out += [(slide * (v - vw), to(2, "stuck"))]
        if current == 0:
            push = self.bridge(va) - ve
            out += [(self.band - push, to(3, 1)), (self.band + push, to(3, -1))]
        elif current:
            out += [(current * ia, to(3, 0))]
        return out

    def rk4(self, s, mode, va, xr, h):
        f = self.rhs
        k1 = f(s, mode, va, xr)
        k2 = f(tuple(a + 0.5 * h * b for a, b in zip(s, k1)), mode, va, xr)
        k3 = f(tuple(a + 0.5 * h * b for a, b in zip(s, k2)), mode, va, xr)
        k4 = f(tuple(a + h * b for a, b in zip(s, k3)), mode, va, xr)
        return tuple(a + h / 6.0 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(s, k1, k2, k3, k4))

    def enter(self, s, to):
        if to[1]:  # the current is at the limit
            s = s[:4] + (to[1] * self.i_max,)
        if to[3] == 0:  # the bridge holds it at 0
            s = s[:4] + (0.0,)
        if to[2] == "stuck":  # one velocity, the momentum kept
            v = (P["mb"] * s[1] + P["mw"] * s[3]) / (P["mb"] + P["mw"])
            s = (s[0], v, s[2], v, s[4])
        return s, to

    def settle(self, s, mode, va, xr):
        for _ in range(10):
            crossed = [(g, i, to) for i, (g, to) in enumerate(self.guards(s, mode, va, xr)) if g < 0]
            if not crossed:
                return s, mode
            s, mode = self.enter(s, min(crossed)[2])
        raise AssertionError("the modes do not settle")

    def advance(self, s, mode, va, xr, t0, span, h):
        """From t0 over `span` at RK4 steps of `h` or less; each switch located by bisection of
        the step it falls in. Returns the state, the mode and the switches [(time, mode)]."""
        s, mode = self.settle(s, mode, va, xr)
        t, events = 0.0, []

        def holds(q, m):
            return all(g > 0 for g, _ in self.guards(q, m, va, xr))

        while span - t > 1e-15:
            dt = min(h, span - t)
            end = self.rk4(s, mode, va, xr, dt)
            if holds(end, mode):
                s, t = end, t + dt
                continue
            lo, hi = 0.0, dt
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if holds(self.rk4(s, mode, va, xr, mid), mode):
                    lo = mid
                else:
                    hi = mid
            s = self.rk4(s, mode, va, xr, hi)
            s, mode = self.enter(s, min((g, i, to) for i, (g, to) in enumerate(self.guards(s, mode, va, xr)) if g <= 0)[2])
            s, mode = self.settle(s, mode, va, xr)
            t += hi
            events.append((t0 + t, mode))
        return s, mode, events


def friction_voltage_at(k):
    """A 24 V pulse for 10 ms and a -24 V one at 50 ms: slides that end stuck."""
    return 24.0 if k < 10 else -24.0 if 50 <= k < 60 else 0.0


def friction_road_at(k):
    """A 40 mm bump from 70 to 90 ms: into both stops."""
    return 0.04 if 70 <= k < 90 else 0.0


FRICTION_INPUTS = (friction_voltage_at, friction_road_at)


def typed(values):
    """fmpy's start arguments for parameter values: pwm_steps is an Integer."""
    return dict(reals={k: v for k, v in values.items() if k != "pwm_steps"},
                integers={k: v for k, v in values.items() if k == "pwm_steps"})


def independent_run(reals, inputs=(voltage_at, road_at)):
    """The scenario through the independent model at 2 us: states at every communication point
    and the switch times."""
    bench = Bench(**reals)
    s, mode, events = (0.0,) * 5, bench.start(), []
    states = [s]
    for k in range(round(T_END / H)):
        s, mode, found = bench.advance(s, mode, inputs[0](k), inputs[1](k), k * H, H, 2e-6)
        states.append(s)
        events += found
    return np.array(states), events


@pytest.fixture(scope="module")
def independent():
    return independent_run(LIMITS)


# Friction and the bridge each alone, friction with the stops and the clamp, and everything.
MECHANISMS = {
    "friction": FRICTION,
    "friction_and_limits": dict(LIMITS, **FRICTION),
    "bridge": BRIDGE,
    "everything": dict(LIMITS, **FRICTION, **BRIDGE),
}


@pytest.fixture(scope="module", params=list(MECHANISMS))
def with_friction(request):
    reals = MECHANISMS[request.param]
    return reals, *independent_run(reals, FRICTION_INPUTS)


def run_cs(u, reals, n, inputs=(voltage_at, road_at), fmu=None, start_k=0):
    """The plant in Co-Simulation through fmpy's FMI 2.0 API: states at every communication point."""
    fmu = fmu or start(u, reals=reals)
    vr = [u.vr[n] for n in STATES]
    out = [fmu.getReal(vr)]
    for k in range(start_k, start_k + n):
        fmu.setReal([u.vr["voltage"], u.vr["road_height"]], [inputs[0](k), inputs[1](k)])
        fmu.doStep(k * H, H)
        out.append(fmu.getReal(vr))
    return fmu, np.array(out)


def test_cosimulation_follows_the_independent_model_through_every_contact_and_clamp(unzipped, independent):
    expected, events = independent
    kinds = {to for _, to in events}
    # The scenario reaches both stops and both current limits.
    assert {m[0] for m in kinds} == {-1, 0, 1} and {m[1] for m in kinds} == {-1, 0, 1}, kinds
    fmu, got = run_cs(unzipped["VcmQuarterCar"], LIMITS, len(expected) - 1)
    stop(fmu)
    for j, name in enumerate(STATES):
        scale = np.max(np.abs(expected[:, j]))
        np.testing.assert_allclose(got[:, j], expected[:, j], rtol=0, atol=1e-10 * scale, err_msg=name)
    assert np.max(np.abs(got[:, 4])) == pytest.approx(3.0, abs=1e-12), "the clamp holds the current at 3 A"
    fmu, free = run_cs(unzipped["VcmQuarterCar"], {}, len(expected) - 1)
    stop(fmu)
    reach, free_reach = (np.max(np.abs(r[:, 2] - r[:, 0])) for r in (got, free))
    assert 0.0563 / 2 < reach < 0.0563 / 2 + 0.6 * (free_reach - 0.0563 / 2), (reach, free_reach)


def test_stick_slip_and_the_bridge_in_cosimulation_follow_the_independent_model(unzipped, with_friction):
    """Slides that end stuck and break away again, and a dead-timed bridge that holds the
    current at 0 between pulses, each alone, friction with the stops and the clamp, and all of
    them: every state at every communication point as the independent model's; stuck, the two
    velocities are one (not a small difference); the friction force never pushes along a slide
    and, stuck, stays within the static friction; the bridge's voltage is its rounded average
    less the dead time's loss against the current, which it holds at exactly 0."""
    reals, expected, events = with_friction
    if "friction_coulomb" in reals:
        assert {m[2] for _, m in events} == {"stuck", 1, -1}, events
    if "motor_stroke" in reals:
        assert {m[0] for _, m in events} == {-1, 0, 1} and {m[1] for _, m in events} == {-1, 0, 1}, events
    if "dead_time" in reals:
        assert {m[3] for _, m in events} == {0, 1, -1}, events
    u = unzipped["VcmQuarterCar"]
    fmu = start(u, **typed(reals))
    vr = [u.vr[n] for n in STATES + ("friction_force", "driver_voltage")]
    rows = [fmu.getReal(vr)]
    for k in range(len(expected) - 1):
        fmu.setReal([u.vr["voltage"], u.vr["road_height"]], [friction_voltage_at(k), friction_road_at(k)])
        fmu.doStep(k * H, H)
        rows.append(fmu.getReal(vr))
    stop(fmu)
    got = np.array(rows)
    for j, name in enumerate(STATES):
        scale = np.max(np.abs(expected[:, j]))
        np.testing.assert_allclose(got[:, j], expected[:, j], rtol=0, atol=1e-10 * scale, err_msg=name)
    bench = Bench(**reals)
    if "dead_time" in reals:
        ia, applied = got[1:, 4], got[1:, 6]
        held = ia == 0.0
        assert 10 < np.count_nonzero(held) < len(ia) - 10, "the current held at 0 between pulses"
        for k in np.flatnonzero(~held & (np.abs(ia) < 0.999 * reals.get("current_limit", math.inf))):
            command = bench.bridge(friction_voltage_at(k))
            assert applied[k] == pytest.approx(command - bench.band * np.sign(ia[k]), abs=1e-12), k
    if "friction_coulomb" not in reals:
        return
    relative, friction = got[:, 1] - got[:, 3], got[:, 5]
    stuck = relative == 0.0
    assert 3 <= np.count_nonzero(stuck) < len(got) - 10, "stuck phases, and slides"
    assert np.all(friction * relative <= 0.0), "friction takes energy only"
    assert np.max(np.abs(friction[stuck])) <= reals["friction_static"] * (1 + 1e-12)
    assert np.all(np.abs(friction[~stuck] + reals["friction_viscous"] * relative[~stuck])
                  == pytest.approx(reals["friction_coulomb"], rel=1e-12)), "Fc while sliding"


@pytest.mark.parametrize("standard", ["fmi2", "fmi3"])
def test_cvode_finds_every_stick_and_slip_through_the_event_indicators(fmu_dir, with_friction, standard):
    """Model Exchange: each slide's end, each breakaway (and, together, each contact and clamp)
    at the independent model's time, through the sliding indicators."""
    reals, expected, events = with_friction
    path = fmu_dir / ("fmi3" if standard == "fmi3" else "") / "VcmQuarterCar.fmu"
    assert_cvode_follows(me_result(path, reals, inputs=FRICTION_INPUTS), FRICTION_INPUTS, expected, events)


def input_changes(inputs, stop_time):
    """The communication points where the stepped inputs change."""
    v, r = inputs
    return [k * H for k in range(1, round(stop_time / H)) if (v(k), r(k)) != (v(k - 1), r(k - 1))]


def stepped_signals(inputs, stop_time):
    """The inputs as fmpy's input table, stepped as the Co-Simulation's: each change at a
    repeated time, the old value and then the new."""
    v, r = inputs
    rows = [(0.0, v(0), r(0))]
    for t in input_changes(inputs, stop_time):
        k = round(t / H)
        rows += [(t, *rows[-1][1:]), (t, v(k), r(k))]
    rows.append((stop_time, *rows[-1][1:]))
    return np.array(rows, dtype=[("time", float), ("voltage", float), ("road_height", float)])


def me_result(fmu_path, reals, stop_time=T_END, relative_tolerance=1e-10, inputs=(voltage_at, road_at),
              output_interval=H, **solver):
    """The plant in Model Exchange under fmpy's CVode, the inputs as the Co-Simulation's
    (stepped: each change at a repeated time), every event recorded."""
    signals = stepped_signals(inputs, stop_time)
    return simulate_fmu(str(fmu_path), fmi_type="ModelExchange", start_values=reals, input=signals,
                        stop_time=stop_time, output_interval=output_interval, relative_tolerance=relative_tolerance,
                        record_events=True, output=list(STATES), **solver)


def state_events(result, input_times):
    """Times recorded twice (an event), less the input changes."""
    t = result["time"]
    doubled = t[1:][np.diff(t) == 0.0]
    return [x for x in np.unique(doubled) if not any(math.isclose(x, i, abs_tol=1e-12) for i in input_times)]


@pytest.mark.parametrize("standard", ["fmi2", "fmi3"])
def test_cvode_finds_every_switch_through_the_event_indicators(fmu_dir, independent, standard):
    """The switches' times as CVode locates them from the event indicators, against the
    independent model's; and the states at the output points."""
    expected, events = independent
    path = fmu_dir / ("fmi3" if standard == "fmi3" else "") / "VcmQuarterCar.fmu"
    assert_cvode_follows(me_result(path, LIMITS), (voltage_at, road_at), expected, events)


def assert_cvode_follows(result, stepped, expected, events):
    """CVode's state events (less the input changes) at the independent switch times (1e-8 s),
    and the states at the output points (the last of a repeated time: after the event) within
    1e-6 of their range."""
    inputs = input_changes(stepped, T_END)
    found = state_events(result, inputs)
    switch_times = sorted({t for t, _ in events if not any(math.isclose(t, i, abs_tol=1e-12) for i in inputs)})
    assert len(found) == len(switch_times), (found, switch_times)
    np.testing.assert_allclose(found, switch_times, rtol=0, atol=1e-8)
    t = result["time"]
    last = [np.flatnonzero(np.isclose(t, k * H, rtol=0, atol=1e-12))[-1] for k in range(len(expected))]
    for j, name in enumerate(STATES):
        scale = np.max(np.abs(expected[:, j]))
        np.testing.assert_allclose(result[name][last], expected[:, j], rtol=0, atol=1e-6 * scale, err_msg=name)


def test_a_fixed_step_importer_finds_every_switch_once(fmu_dir, independent):
    """fmpy's forward Euler at 10 us (its step is the output interval) detects an event, as a
    fixed-step loop like fmusim's does, by comparing each indicator's sign with the one before
    its step. Every switch is found once (the indicators keep their sign across the event that
    switches the mode), near the independent time (within 20 steps: Euler's own first-order
    error moves the later switches by up to 10). Its only other events come one step after an
    input change, which it compares with the indicators before the change."""
    _, events = independent
    h = 1e-5
    inputs = input_changes((voltage_at, road_at), T_END)
    result = me_result(fmu_dir / "VcmQuarterCar.fmu", LIMITS, solver="Euler", step_size=h, output_interval=h)
    found = state_events(result, inputs)
    switches = sorted({t for t, _ in events if not any(math.isclose(t, i, abs_tol=1e-12) for i in inputs)})
    after_input = [f for f in found if any(math.isclose(f, i + h, abs_tol=1e-12) for i in inputs)]
    own = [f for f in found if f not in after_input]
    assert len(own) == len(switches), (own, switches)
    np.testing.assert_allclose(own, switches, rtol=0, atol=20 * h)


def test_a_body_pushed_onto_a_stop_stays_on_it_without_chattering(unzipped, fmu_dir):
    """24 V pushes the body up onto the extension stop and keeps it there. It bounces off a
    few times (the contact's restitution is about 0.55), each bounce shorter, and then stays:
    the switches end. (The tyre is undamped, so the two masses go on oscillating together on it;
    the stop holds through that.) The same in Co-Simulation, at every communication point, and
    in Model Exchange, where CVode's events end."""
    reals = dict(motor_stroke=56.3e-3)
    u = unzipped["VcmQuarterCar"]
    fmu, cs = run_cs(u, reals, 2000, inputs=(lambda k: 24.0, lambda k: 0.0))
    stop(fmu)
    on_stop = (cs[:, 2] - cs[:, 0]) < -0.0563 / 2
    changes = np.flatnonzero(np.diff(on_stop.astype(int)))
    assert 2 <= len(changes) < 20 and on_stop[-1], changes
    assert changes[-1] < 1000, f"still bouncing after 1 s: {changes}"
    off = np.diff(changes)[1::2]  # the flights between contacts
    assert np.all(np.diff(off) < 0), f"each flight shorter: {off}"
    constant = (lambda k: 24.0, lambda k: 0.0)
    me = me_result(fmu_dir / "VcmQuarterCar.fmu", reals, stop_time=2.0, relative_tolerance=1e-8, inputs=constant)
    events = state_events(me, [])
    assert len(changes) <= len(events) < 40 and events[-1] < 1.0, f"events: {events}"


def test_the_static_equilibrium_on_a_stop_is_a_rest_point(unzipped):
    """At the static equilibrium on the extension stop (kF*ia + Ks*d + Kc*(d + S/2) = 0 on
    the body, no tyre force, ia = 24 V/Ra), set as Model Exchange states, the event iteration
    enters the stop's mode, every derivative is 0 and no event indicator is at its boundary."""
    u = unzipped["VcmQuarterCar"]
    fmu = initialise(FMU2Model(guid=u.md.guid, unzipDirectory=u.directory, modelIdentifier="VcmQuarterCar",
                               instanceName="rest"), u, reals=dict(motor_stroke=56.3e-3))
    fmu.setReal([u.vr["voltage"]], [24.0])
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    ia = 24.0 / P["ra"]
    d = -(P["kf"] * ia + 1e5 * 0.0563 / 2) / (P["ks"] + 1e5)
    fmu.setContinuousStates(reals(5, [-d, 0.0, 0.0, 0.0, ia]), 5)
    fmu.enterEventMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    dx, z = reals(5), reals(8)
    fmu.getDerivatives(dx, 5)
    fmu.getEventIndicators(z, 8)
    force = fmu.getReal([u.vr["stop_force"]])[0]
    fmu.terminate()
    fmu.freeInstance()
    assert max(abs(v) for v in dx) < 1e-9, list(dx)
    assert force == pytest.approx(-P["kf"] * ia - P["ks"] * d, rel=1e-12)
    assert z[0] < 0 < min(z[1:]) and min(abs(v) for v in z) > 1e-4, "in contact with the extension stop only"


def test_a_saved_state_in_contact_and_at_the_clamp_continues_bit_for_bit(unzipped, independent):
    """An FMU state serialized inside a contact (the mode is part of it) and restored into a fresh
    instance continues exactly as the original."""
    u = unzipped["VcmQuarterCar"]
    _, events = independent
    fmu, _ = run_cs(u, LIMITS, 30)
    blob = fmu.serializeFMUstate(fmu.getFMUstate())
    _, original = run_cs(u, LIMITS, 40, fmu=fmu, start_k=30)
    stop(fmu)
    fresh = start(u, reals=LIMITS)
    fresh.setFMUstate(fresh.deSerializeFMUstate(blob))
    _, restored = run_cs(u, LIMITS, 40, fmu=fresh, start_k=30)
    stop(fresh)
    np.testing.assert_array_equal(restored, original)
    assert any(30 * H < t < 70 * H for t, _ in events), "the continuation switches modes"


@pytest.mark.parametrize("code", [-1, 9, 1 << 30])
def test_a_blob_with_a_mode_out_of_range_is_refused(unzipped, code):
    """The saved mode (field `limits.mode`, an Int32 0..8) patched out of range, with the blob's
    length and checksum made right: the restore is refused with a message naming the field, and
    the instance keeps its own state."""
    from test_fmu_state import patched, sealed
    u = unzipped["VcmQuarterCar"]
    fmu, _ = run_cs(u, LIMITS, 30)
    blob = fmu.serializeFMUstate(fmu.getFMUstate())
    name = b"limits.mode"
    at = blob.index(struct.pack("<H", len(name)) + name + b"I") + 2 + len(name) + 1
    assert 0 <= struct.unpack_from("<i", blob, at)[0] < 9
    bad = sealed(patched(blob[:-4], at, "<i", code))
    before = fmu.getReal([u.vr[n] for n in STATES])
    with pytest.raises(FMICallException):
        fmu.setFMUstate(fmu.deSerializeFMUstate(bad))
    assert any("limits.mode" in m.text and str(code) in m.text for m in errors()), [m.text for m in MESSAGES]
    assert fmu.getReal([u.vr[n] for n in STATES]) == before
    stop(fmu)


@pytest.mark.parametrize(
    ("reals", "text"),
    [
        (dict(current_limit=-1.0), "current_limit"),
        (dict(thrust_limit=-87.0), "thrust_limit"),
        (dict(motor_stroke=-0.05), "motor_stroke"),
        (dict(motor_stroke=0.05, stop_stiffness=0.0), "stop_stiffness"),
        (dict(motor_stroke=0.05, stop_damping=-1.0), "stop_damping"),
    ],
)
def test_bad_limits_are_refused_at_initialisation(unzipped, reals, text):
    u = unzipped["VcmQuarterCar"]
    with pytest.raises(FMICallException):
        start(u, instance_name="bad_limits", reals=reals)
    assert any(text in m.text for m in errors("bad_limits")), [m.text for m in MESSAGES]


def test_thrust_limit_is_a_current_limit_and_the_smaller_one_holds(unzipped):
    """87 N at kF = 8.2 N/A is 10.61 A; a 16.4 N thrust limit under a 10.6 A current limit
    holds the current at 2 A, and the driver's voltage drops to what holds it there."""
    u = unzipped["VcmQuarterCar"]
    fmu, cs = run_cs(u, dict(current_limit=10.6, thrust_limit=16.4), 50, inputs=(lambda k: 24.0, lambda k: 0.0))
    force, applied = fmu.getReal([u.vr["actuator_force"], u.vr["driver_voltage"]])
    x, v, xw, vw, ia = cs[-1]
    stop(fmu)
    assert np.max(cs[:, 4]) == 2.0 and force == pytest.approx(16.4, rel=1e-15)
    assert applied == pytest.approx(P["kb"] * (v - vw) + P["ra"] * 2.0, rel=1e-12) and applied < 24.0


def test_limits_directional_derivatives_are_the_modes_jacobian(unzipped):
    """In contact and at the clamp, the directional derivatives of the state derivatives and of
    stop_force and driver_voltage equal central differences of the same mode (the mode holds
    while the importer moves the states), and are non-zero only where dependencies are declared."""
    u = unzipped["VcmQuarterCar"]
    fmu = initialise(FMU2Model(guid=u.md.guid, unzipDirectory=u.directory, modelIdentifier=u.md.modelExchange.modelIdentifier,
                               instanceName="jacobian"), u, reals=dict(LIMITS, current_limit=1.0))
    fmu.setReal([u.vr["voltage"]], [24.0])
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    # A state past the compression stop (pushing) with the current above the clamp: the event
    # settles both.
    x0 = [0.0, 0.1, 0.03, -0.2, 1.5]
    fmu.setContinuousStates(reals(5, x0), 5)
    fmu.enterEventMode()
    moved = fmu.newDiscreteStates()[3]
    fmu.enterContinuousTimeMode()
    got = reals(5)
    fmu.getContinuousStates(got, 5)
    x = np.array(got)
    assert moved and x[4] == 1.0, "the clamp set the current to its limit and said so"
    unknowns = ["body_acceleration", "wheel_acceleration", "coil_current_rate", "stop_force", "driver_voltage"]
    uvr = [u.vr[n] for n in unknowns]
    declared = {o.variable.name: {d.name for d in o.dependencies} for o in u.md.outputs + u.md.derivatives}
    for j, name in enumerate(STATES):
        seed = np.zeros(5)
        seed[j] = 1.0
        dv = fmu.getDirectionalDerivative(uvr, [u.vr[name]], [1.0])
        step = 1e-6 * max(1.0, abs(x[j]))
        values = []
        for sign in (1, -1):
            fmu.setContinuousStates(reals(5, x + sign * step * seed), 5)
            values.append(np.array(fmu.getReal(uvr)))
        fmu.setContinuousStates(reals(5, x), 5)
        central = (values[0] - values[1]) / (2 * step)
        np.testing.assert_allclose(dv, central, rtol=1e-6, atol=1e-6, err_msg=name)
        for unknown, value in zip(unknowns, dv):
            if value != 0.0:
                assert name in declared[unknown], (unknown, name)
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
def test_fmi3_equals_fmi2_with_every_mechanism_on(fmu_dir, interface):
    """The stops, the clamp, friction and the bridge all on, the stick-slip inputs: the FMI 3.0
    FMU's outputs equal the FMI 2.0 FMU's bit for bit, in Co-Simulation and under CVode."""
    reals = MECHANISMS["everything"]
    signals = stepped_signals(FRICTION_INPUTS, T_END)
    outputs = list(STATES) + ["stop_force", "driver_voltage", "friction_force"]
    results = [simulate_fmu(str(path), fmi_type=interface, start_values=reals, input=signals, stop_time=T_END,
                            output_interval=H, step_size=H, relative_tolerance=1e-10, output=outputs)
               for path in (fmu_dir / "VcmQuarterCar.fmu", fmu_dir / "fmi3" / "VcmQuarterCar.fmu")]
    assert len(results[0]) == len(results[1]) > 100
    for name in outputs:
        np.testing.assert_array_equal(results[1][name], results[0][name], err_msg=name)
    assert np.any(results[0]["friction_force"] != 0.0) and np.any(results[0]["stop_force"] != 0.0)
