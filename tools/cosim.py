"""Closed-loop co-simulation of the project's FMUs with fmpy: a scripted master and the
paper's figures of merit.

The master advances RoadProfile, a controller FMU (AdrcController or PidController) and
VcmQuarterCar by the controller's sample time h. At t_k it reads the road height and the body
displacement, then either

- "gauss-seidel" (the paper's loop): steps the controller first and feeds its fresh command u_k
  to the plant, so the plant sees u_k over [t_k, t_k+1) with no delay; or
- "jacobi" (a parallel master): steps everything from the outputs at t_k, so the plant sees the
  previous command u_k-1: one sample of delay.

The road height at t_k is set before the plant's outputs are read (its tyre deflection feeds
the road through) and held over the step, in both, as in the native simulator
(`src/simulate.rs`), which the Gauss-Seidel run reproduces sample by sample.
"""
from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

SAMPLE_TIME = 0.001
PLANT_OUTPUTS = (
    "body_displacement",
    "body_velocity",
    "body_acceleration",
    "wheel_displacement",
    "wheel_velocity",
    "suspension_deflection",
    "tire_deflection",
    "coil_current",
    "actuator_force",
)


@dataclass(frozen=True)
class Scenario:
    """What the loop drives: the same scenarios as `vcm_adrc::simulate::Scenario`."""

    name: str
    setpoint: float
    road_profile: int  # RoadProfile's `profile` parameter
    duration: float
    voltage_limit: float | None = None
    # The plant's sensor settings, (name, value) pairs; with any, the controller reads the
    # plant's measured_displacement instead of body_displacement.
    sensor: tuple = ()
    # The plant's limits (current, thrust, end-stops), (name, value) pairs.
    limits: tuple = ()


SCENARIOS = {
    "step": Scenario("step", setpoint=0.02, road_profile=0, duration=1.0),
    "bump": Scenario("bump", setpoint=0.0, road_profile=1, duration=1.0),
    "cam": Scenario("cam", setpoint=0.0, road_profile=2, duration=3.6, voltage_limit=24.0),
}

# The bench as the paper measured it, as far as it is modelled: the cam at 24 V, read through the
# 20 um laser (+-50 mm) and the 16-bit DAQ (vcm_adrc::sensor::SensorParams::BENCH).
BENCH_SENSOR = Scenario("cam_bench_sensor", setpoint=0.0, road_profile=2, duration=3.6, voltage_limit=24.0,
                        sensor=(("sensor_resolution", 20e-6), ("sensor_range", 0.05), ("daq_bits", 16)))

# That on the plant with Table 1's limits: the driver's 10.6 A, the motor's 87 N and its 56.3 mm
# stroke with the end-stops (vcm_adrc::limits::Limits::TABLE_1).
BENCH = Scenario("cam_bench", setpoint=0.0, road_profile=2, duration=3.6, voltage_limit=24.0,
                 sensor=BENCH_SENSOR.sensor,
                 limits=(("current_limit", 10.6), ("thrust_limit", 87.0), ("motor_stroke", 56.3e-3)))

CONTROLLERS = {"ADRC": "AdrcController", "PID": "PidController"}


class Fmu:
    """One instantiated, initialised co-simulation FMU, FMI 2.0 or FMI 3.0 (from its model
    description), addressed by variable names."""

    def __init__(self, path: Path, instance_name: str, start_values: dict | None = None,
                 unpacked: tuple | None = None):
        """`unpacked`: (model description, unzip directory) of an FMU extracted before, to make
        several instances of it without extracting it again."""
        md, unzip_dir = unpacked or (read_model_description(str(path)), extract(str(path)))
        self.model_description, self.unzip_dir = md, unzip_dir
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.fmi3 = self.model_description.fmiVersion.startswith("3")
        self.slave = (FMU3Slave if self.fmi3 else FMU2Slave)(
            guid=self.model_description.guid,  # fmpy's name for FMI 3.0's instantiationToken too
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.model_description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.slave.instantiate()
        if self.fmi3:
            self.slave.enterInitializationMode(startTime=0.0)
        else:
            self.slave.setupExperiment(startTime=0.0)
            self.slave.enterInitializationMode()
        for name, value in (start_values or {}).items():
            self.set(**{name: value})
        self.slave.exitInitializationMode()

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def get(self, *names: str) -> list[float]:
        vrs = [self.vr(n) for n in names]
        return self.slave.getFloat64(vrs) if self.fmi3 else self.slave.getReal(vrs)

    def set(self, **values) -> None:
        for name, value in values.items():
            kind = self.variables[name].type
            if kind == "Boolean":
                self.slave.setBoolean([self.vr(name)], [bool(value)])
            elif kind in ("Integer", "Int32"):
                (self.slave.setInt32 if self.fmi3 else self.slave.setInteger)([self.vr(name)], [int(value)])
            elif self.fmi3:
                self.slave.setFloat64([self.vr(name)], [float(value)])
            else:
                self.slave.setReal([self.vr(name)], [float(value)])

    def step(self, t: float, h: float) -> None:
        self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()
        shutil.rmtree(self.unzip_dir, ignore_errors=True)


@dataclass
class Trace:
    """Samples at t_k = k*h, k = 0..N: plant outputs at t_k and the command u_k."""

    time: np.ndarray
    setpoint: float
    road_height: np.ndarray
    voltage: np.ndarray
    plant: dict[str, np.ndarray] = field(default_factory=dict)


def run_closed_loop(
    fmu_dir: Path,
    controller: str,
    scenario: Scenario,
    master: str = "gauss-seidel",
    h: float = SAMPLE_TIME,
    plant_path: Path | None = None,
    controller_path: Path | None = None,
) -> Trace:
    """Co-simulates `controller` ("ADRC" or "PID") with the plant and the road; `plant_path`
    swaps in another plant FMU with VcmQuarterCar's inputs and PLANT_OUTPUTS' outputs used, and
    `controller_path` another controller FMU with the controllers' `reference`,
    `measured_displacement`, `voltage` and `sample_time`."""
    if master not in ("gauss-seidel", "jacobi"):
        raise ValueError(f"unknown master {master!r}")
    limit = {} if scenario.voltage_limit is None else {"limit_voltage": True, "voltage_limit": scenario.voltage_limit}
    road = Fmu(fmu_dir / "RoadProfile.fmu", "road", {"profile": scenario.road_profile})
    ctrl = Fmu(controller_path or fmu_dir / f"{CONTROLLERS[controller]}.fmu", "controller", {"sample_time": h, **limit})
    plant = Fmu(plant_path or fmu_dir / "VcmQuarterCar.fmu", "plant", dict(scenario.sensor + scenario.limits))
    samples = round(scenario.duration / h)
    rows, roads, voltages = [], [], []
    try:
        for k in range(samples + 1):
            t = k * h
            (xr,) = road.get("road_height")
            # Set the road first: tire_deflection feeds it through, so it reads xr(t_k) - xw(t_k).
            plant.set(road_height=xr)
            outputs = plant.get(*PLANT_OUTPUTS)
            (previous_command,) = ctrl.get("voltage")
            measured = plant.get("measured_displacement")[0] if scenario.sensor else outputs[0]
            ctrl.set(reference=scenario.setpoint, measured_displacement=measured)
            ctrl.step(t, h)
            (command,) = ctrl.get("voltage")
            rows.append(outputs)
            roads.append(xr)
            voltages.append(command)
            if k < samples:
                applied = command if master == "gauss-seidel" else previous_command
                plant.set(voltage=applied)
                plant.step(t, h)
                road.step(t, h)
    finally:
        for fmu in (road, ctrl, plant):
            fmu.close()
    table = np.array(rows)
    return Trace(
        time=np.arange(samples + 1) * h,
        setpoint=scenario.setpoint,
        road_height=np.array(roads),
        voltage=np.array(voltages),
        plant={name: table[:, i] for i, name in enumerate(PLANT_OUTPUTS)},
    )


def _settling_time(time, x, target, band):
    outside = np.nonzero(np.abs(x - target) > band * abs(target))[0]
    if outside.size == 0:
        return float(time[0])
    last = outside[-1]
    return float(time[last + 1]) if last + 1 < len(time) else None


def _rms(x) -> float:
    return float(np.sqrt(np.cumsum(x * x)[-1] / len(x))) if len(x) else 0.0


def metrics(trace: Trace) -> dict[str, float | None]:
    """The figures of `vcm_adrc::metrics::Metrics`, with the same definitions."""
    x = trace.plant["body_displacement"]
    target = trace.setpoint
    step = target != 0.0
    direction = np.sign(target)
    reached = np.nonzero(direction * x >= 0.5 * abs(target))[0] if step else np.array([], dtype=int)
    return {
        "overshoot": float(max(0.0, np.max(direction * (x - target)))) if step else 0.0,
        "rise_time_50": float(trace.time[reached[0]]) if reached.size else None,
        "settling_time_5": _settling_time(trace.time, x, target, 0.05) if step else None,
        "settling_time_2": _settling_time(trace.time, x, target, 0.02) if step else None,
        "peak_body_displacement": float(np.max(np.abs(x))),
        "peak_suspension_deflection": float(np.max(np.abs(trace.plant["suspension_deflection"]))),
        "peak_tire_deflection": float(np.max(np.abs(trace.plant["tire_deflection"]))),
        # Summed in order (cumsum), as Rust's iterator sum: np.mean sums pairwise, which differs
        # in the last bits, and the sweep's engines must agree bit for bit.
        "rms_body_acceleration": _rms(trace.plant["body_acceleration"]),
        "peak_voltage": float(np.max(np.abs(trace.voltage))),
        "peak_current": float(np.max(np.abs(trace.plant["coil_current"]))),
    }
