"""Closed loop of the project's FMUs through their Model Exchange interface, with fmpy's
low-level API (`fmpy.fmi2.FMU2Model`) and fmpy's CVode (`fmpy.sundials.CVodeSolver`): what a
Modelica tool that imports the FMUs does, in a page of Python. Same scenarios, trace and
figures of merit as `cosim.py`, so the two interfaces can be compared run for run.

Who does what:

- VcmQuarterCar has five continuous states (x, x', xw, xw', ia); CVode integrates them from the
  FMU's fmi2GetDerivatives (rtol default 1e-10, absolute tolerance rtol times the FMU's
  nominals).
- AdrcController and PidController are sampled: they have no continuous states and announce
  a time event at every sample instant start + k*sample_time (nextEventTime of
  fmi2NewDiscreteStates). In Event Mode at such an instant they take the sample with the
  inputs set then; their `voltage` is held between events.
- RoadProfile has no states; its height is a function of time. With the half-sine bump it
  announces the bump's start and end, where the road's slope jumps, as time events.

The event loop, from t = start:

1. Event Mode at t (after fmi2ExitInitializationMode, the initial event): the road's height
   xr(t) -> the plant's road_height; the plant's outputs are read; body_displacement -> the
   controller's measured_displacement; the controller's fmi2NewDiscreteStates takes the sample
   (if t is a sample instant); its voltage -> the plant; every FMU's fmi2NewDiscreteStates
   is called until none needs another (these FMUs never ask for one) and reports its next time
   event. At a sample instant the plant's outputs, the road height and the command are recorded:
   the Trace holds the same instants as cosim.py's.
2. The next event is the smallest announced nextEventTime (and the stop time). Every FMU
   enters Continuous-Time Mode; CVode is restarted (the voltage has just jumped, so the
   solution's derivative is discontinuous) and integrates exactly onto the next event
   (CVODE's stop time, no stepping past it). The voltage stays as set in Event Mode. At every
   right-hand-side evaluation the master sets the time on the plant and on the road, reads the
   road's height and sets it on the plant (`road="continuous"`, the default: the continuous
   road an ME importer sees), or leaves the height held from the last sample instant
   (`road="sampled"`: the zero-order hold of cosim.py and of the native loop, so that the
   two interfaces can be compared to the solver's accuracy).
3. At the event time every FMU gets fmi2SetTime and fmi2EnterEventMode; back to 1.

With the paper's loop (controller before plant, no computation delay) this is cosim.py's
Gauss-Seidel master with the plant's exact step replaced by CVode: the plant sees u_k over
[t_k, t_k+1). `tests/python/test_model_exchange.py` compares the two.
"""
from __future__ import annotations

import ctypes
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model
from fmpy.sundials import CVodeSolver
from fmpy.sundials.libraries import sundials_cvode
from fmpy.sundials.sundials_types import sunrealtype

from cosim import CONTROLLERS, PLANT_OUTPUTS, SAMPLE_TIME, SCENARIOS, Fmu, Scenario, Trace, metrics

# fmpy binds CVODE only in part; the stop time lets CVode end exactly on the next event.
_set_stop_time = sundials_cvode.CVodeSetStopTime
_set_stop_time.argtypes = [ctypes.c_void_p, sunrealtype]
_set_stop_time.restype = ctypes.c_int

ROAD_MODES = ("continuous", "sampled")


class MeFmu(Fmu):
    """One Model Exchange instance, initialised: in Event Mode at the start time (the initial
    event). Addressed by variable names like `cosim.Fmu`, whose get/set/close it shares."""

    def __init__(self, path: Path, instance_name: str, start_values: dict | None = None, callbacks=None):
        self.model_description = read_model_description(str(path))
        self.unzip_dir = extract(str(path))
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.fmi3 = False  # FMI 2.0's Model Exchange (`cosim.Fmu`'s get/set read this)
        self.slave = FMU2Model(
            guid=self.model_description.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.model_description.modelExchange.modelIdentifier,
            instanceName=instance_name,
        )
        self.slave.instantiate(callbacks=callbacks)
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        for name, value in (start_values or {}).items():
            self.set(**{name: value})
        self.slave.exitInitializationMode()

    def update(self) -> float | None:
        """fmi2NewDiscreteStates until no new iteration is needed: the next time event, if any."""
        while True:
            needed, terminate, _, _, defined, next_time = self.slave.newDiscreteStates()
            if terminate:
                raise RuntimeError(f"{self.slave.instanceName} asked to terminate the simulation")
            if not needed:
                return next_time if defined else None

    def step(self, t: float, h: float) -> None:
        raise TypeError("a Model Exchange instance has no fmi2DoStep; the master integrates it")


class _NoInputs:
    """CVodeSolver calls input.apply(t) from its root function; there are no event indicators."""

    def apply(self, *args, **kwargs) -> None:
        pass


class PlantSolver:
    """fmpy's CVode on the plant's continuous states, restarted at each event and stopped
    exactly on the next one. `at_time(t)` runs before every right-hand-side evaluation (after
    the plant's fmi2SetTime): the master's hook to set time-dependent inputs."""

    def __init__(self, plant: MeFmu, rtol: float, start_time: float, at_time=None):
        self.plant = plant
        self.at_time = at_time
        self.rhs_evaluations = 0
        model = plant.slave
        self.solver = CVodeSolver(
            nx=plant.model_description.numberOfContinuousStates,
            nz=plant.model_description.numberOfEventIndicators,
            get_x=model.getContinuousStates,
            set_x=model.setContinuousStates,
            get_dx=model.getDerivatives,
            get_z=model.getEventIndicators,
            get_nominals=model.getNominalsOfContinuousStates,
            set_time=self._set_time,
            input=_NoInputs(),
            startTime=start_time,
            relativeTolerance=rtol,
        )

    def _set_time(self, t: float) -> None:
        self.rhs_evaluations += 1
        self.plant.slave.setTime(t)
        if self.at_time is not None:
            self.at_time(t)

    def advance(self, t: float, t_next: float) -> None:
        """Integrates from the event at t to the next event at t_next (Continuous-Time Mode);
        the plant is left at t_next with the states there."""
        # An interval of a few ulps (two events a hair apart) holds nothing to integrate.
        if t_next - t > 1e-12 * max(1.0, abs(t)):
            self.solver.reset(t)  # CVodeReInit from the FMU's states: the inputs just jumped
            if _set_stop_time(self.solver.cvode_mem, t_next) != 0:
                raise RuntimeError("CVodeSetStopTime failed")
            _, _, reached = self.solver.step(t, t_next)
            if reached != t_next:
                raise RuntimeError(f"CVode stopped at {reached!r}, not at the event {t_next!r}")
        self.plant.slave.setTime(t_next)
        if self.at_time is not None:
            self.at_time(t_next)


@dataclass
class MeTrace(Trace):
    """A `cosim.Trace` (at the controller's sample instants) plus every event time of the run
    and the number of right-hand-side evaluations CVode needed."""

    events: np.ndarray = field(default_factory=lambda: np.array([]))
    rhs_evaluations: int = 0


def run_closed_loop(
    fmu_dir: Path,
    controller: str,
    scenario: Scenario,
    rtol: float = 1e-10,
    h: float = SAMPLE_TIME,
    road: str = "continuous",
    callbacks=None,
) -> MeTrace:
    """Runs `controller` ("ADRC" or "PID") with the plant and the road in Model Exchange.

    `road="continuous"` evaluates the road at every right-hand-side evaluation; "sampled"
    holds it from one sample instant to the next, as cosim.py does. `callbacks` is an
    `fmi2CallbackFunctions` for every instance (fmpy's default logger if None)."""
    if road not in ROAD_MODES:
        raise ValueError(f"unknown road mode {road!r}, expected one of {ROAD_MODES}")
    limit = {} if scenario.voltage_limit is None else {"limit_voltage": True, "voltage_limit": scenario.voltage_limit}
    road_fmu = MeFmu(fmu_dir / "RoadProfile.fmu", "road", {"profile": scenario.road_profile}, callbacks)
    ctrl = MeFmu(fmu_dir / f"{CONTROLLERS[controller]}.fmu", "controller", {"sample_time": h, **limit}, callbacks)
    plant = MeFmu(fmu_dir / "VcmQuarterCar.fmu", "plant", None, callbacks)
    fmus = (road_fmu, plant, ctrl)
    road_vr, plant_road_vr = [road_fmu.vr("road_height")], [plant.vr("road_height")]

    def road_to_plant(t: float) -> None:
        road_fmu.slave.setTime(t)
        plant.slave.setReal(plant_road_vr, road_fmu.slave.getReal(road_vr))

    stop = round(scenario.duration / h) * h  # the last sample instant, as in cosim.py
    times, rows, roads, voltages, events = [], [], [], [], []
    try:
        solver = PlantSolver(plant, rtol, 0.0, road_to_plant if road == "continuous" else None)
        t, next_sample = 0.0, None
        while True:
            # Event Mode at t.
            (xr,) = road_fmu.get("road_height")
            next_road = road_fmu.update()
            is_sample = next_sample is None or t == next_sample
            if road == "continuous" or is_sample:
                plant.set(road_height=xr)
            outputs = plant.get(*PLANT_OUTPUTS)
            ctrl.set(reference=scenario.setpoint, measured_displacement=outputs[0])
            announced = ctrl.update()  # takes the sample if t is a sample instant
            (command,) = ctrl.get("voltage")
            plant.set(voltage=command)
            plant.update()
            if announced != next_sample:  # the controller took a sample at t
                times.append(t)
                rows.append(outputs)
                roads.append(xr)
                voltages.append(command)
            next_sample = announced
            events.append(t)
            if t >= stop:
                break
            t_next = min(x for x in (next_sample, next_road, stop) if x is not None)
            for fmu in fmus:
                fmu.slave.enterContinuousTimeMode()
            solver.advance(t, t_next)  # the plant and (continuous) the road are at t_next
            t = t_next
            for fmu in fmus:
                fmu.slave.setTime(t)
                fmu.slave.enterEventMode()
    finally:
        for fmu in fmus:
            fmu.close()
    table = np.array(rows)
    return MeTrace(
        time=np.array(times),
        setpoint=scenario.setpoint,
        road_height=np.array(roads),
        voltage=np.array(voltages),
        plant={name: table[:, i] for i, name in enumerate(PLANT_OUTPUTS)},
        events=np.array(events),
        rhs_evaluations=solver.rhs_evaluations,
    )


def drive_plant(
    fmu_dir: Path, time: np.ndarray, voltage: np.ndarray, road_height: np.ndarray, rtol: float = 1e-10, callbacks=None
) -> dict[str, np.ndarray]:
    """The plant alone in Model Exchange, its inputs held from each time[k] to time[k+1] (a
    time event at each): its outputs at every time[k], as `Trace.plant` has them. Driven by a
    co-simulation trace, this compares CVode with the plant's exact co-simulation step."""
    plant = MeFmu(fmu_dir / "VcmQuarterCar.fmu", "plant", None, callbacks)
    rows = []
    try:
        solver = PlantSolver(plant, rtol, float(time[0]))
        for k, t in enumerate(time):
            if k:
                plant.slave.setTime(float(t))
                plant.slave.enterEventMode()
            plant.set(voltage=float(voltage[k]), road_height=float(road_height[k]))
            rows.append(plant.get(*PLANT_OUTPUTS))
            plant.update()
            if k + 1 < len(time):
                plant.slave.enterContinuousTimeMode()
                solver.advance(float(t), float(time[k + 1]))
    finally:
        plant.close()
    table = np.array(rows)
    return {name: table[:, i] for i, name in enumerate(PLANT_OUTPUTS)}


def main(fmu_dir: Path) -> None:
    """Prints the figures of merit of both interfaces and their largest differences."""
    import cosim

    for scenario in ("step", "bump"):
        for controller in CONTROLLERS:
            cs = cosim.run_closed_loop(fmu_dir, controller, SCENARIOS[scenario])
            for road in ROAD_MODES:
                me = run_closed_loop(fmu_dir, controller, SCENARIOS[scenario], road=road)
                dx = np.max(np.abs(me.plant["body_displacement"] - cs.plant["body_displacement"]))
                du = np.max(np.abs(me.voltage - cs.voltage))
                m_me, m_cs = metrics(me), metrics(cs)
                peak = (m_me["peak_body_displacement"] * 1e3, m_cs["peak_body_displacement"] * 1e3)
                print(
                    f"{scenario:5} {controller:4} road {road:10}: samples {len(me.time)}, events {len(me.events)}, "
                    f"rhs {me.rhs_evaluations}; max |dx| {dx:.2e} m, max |du| {du:.2e} V; "
                    f"peak body ME {peak[0]:.6f} mm, CS {peak[1]:.6f} mm"
                )


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "target/fmu"))
