"""Monte Carlo and grid sweeps of the closed loop on dask.distributed: `cargo xtask sweep`.

    python tools/sweep.py STUDY.toml --out DIR [--workers N] [--scheduler tcp://HOST:PORT]
                          [--engine fmu|fmpy|native] [--batch N] [--fmu-dir D] [--native-bin B]
                          [--master-bin B] [--case-timeout S]

The study file (TOML, see studies/robustness.toml) names the parameters that vary by FMU
variable name (`plant.body_mass`, `controller.beta11`, `road.seed`), each with a distribution
(uniform, normal, lognormal, all with bounds) or a grid, the controllers, scenarios and
saturation voltages, the number of samples and the seed. It is checked completely, against the
FMUs' model descriptions, before anything runs; an error names the file and the line.

Cases. The combinations are scenario x voltage limit x grid values x controller (controller
innermost); case n is combination n % C of sample s = n // C. The random parameters of sample s
are drawn, in the study file's order, from numpy's default_rng(SeedSequence(seed,
spawn_key=(s,))): every case is reproducible from the seed and its case number alone, and ADRC
and PID see the same parameter sets (paired comparisons).

Engines. `fmu` (default) co-simulates RoadProfile, the controller FMU and VcmQuarterCar (or the
study's own FMUs, `[fmus]`) in target/release/cosim_master, a Rust master that calls the FMUs'
C functions with no Python between the steps: each worker process starts one, which loads every
FMU once and reuses its instances with fmi2Reset, and feeds it its batches; a case that does not
finish within --case-timeout seconds is recorded as failed, the master is restarted and the
batch goes on. `fmpy` is the same master written in Python over fmpy (the reference: both give
the same metrics bit for bit). Both couple Gauss-Seidel (the controller stepped before the
plant, as tools/cosim.py) or, with `master = "jacobi"` in the study, Jacobi. `native` runs
target/release/sweep_cases (the Rust library's simulator, Gauss-Seidel) on batches of cases.

Results. DIR/results.csv gets one row per finished case as soon as its batch finishes (flushed
and fsynced): case number, sample, controller, scenario, voltage limit, every varied parameter,
every metric, the status (ok / failed), the error, the engine and the seconds it took. Rerunning
with the same --out resumes: finished cases (failed ones too) are never redone or duplicated; a
row cut short by a kill is dropped and redone. DIR/summary.md and DIR/*.png are written at the
end (also with --summary-only).
"""
from __future__ import annotations

import argparse
import csv
import ctypes
import difflib
import hashlib
import itertools
import json
import math
import os
import re
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from figures_of_merit import table_columns

TOOLS = Path(__file__).resolve().parent
PROJECT_ROOT = TOOLS.parent

METRICS = (
    "overshoot",
    "rise_time_50",
    "settling_time_5",
    "settling_time_2",
    "peak_body_displacement",
    "peak_suspension_deflection",
    "peak_tire_deflection",
    "rms_body_acceleration",
    "peak_voltage",
    "peak_current",
)
CONTROLLER_FMUS = {"ADRC": "AdrcController", "PID": "PidController"}
FMU_ROLES = {"plant": "VcmQuarterCar", "road": "RoadProfile", "adrc": "AdrcController", "pid": "PidController"}
# What the master reads from and writes to the plant (a user's plant FMU must have these).
PLANT_INPUTS = ("voltage", "road_height")
PLANT_OUTPUTS = ("body_displacement", "body_acceleration", "suspension_deflection", "tire_deflection", "coil_current")
BUILTIN_SCENARIOS = {
    "step": {"setpoint": 0.02, "stop_time": 1.0, "road": {"profile": 0}},
    "bump": {"setpoint": 0.0, "stop_time": 1.0, "road": {"profile": 1}},
    # ISO 8608 class C (road_class 2) at the RoadProfile's default 20 m/s.
    "iso_c": {"setpoint": 0.0, "stop_time": 2.0, "road": {"profile": 3, "road_class": 2}},
}
DISTRIBUTIONS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std", "low", "high"),
    "lognormal": ("median", "sigma", "low", "high"),
}
TOP_LEVEL = {"name", "description", "seed", "samples", "stop_time", "controllers", "scenarios",
             "voltage_limits", "fmus", "set", "parameters", "scenario", "master", "report"}
MASTERS = ("gauss-seidel", "jacobi")
ENGINES = ("fmu", "fmpy", "native")
# Cases per task: enough that dask's per-task cost (milliseconds) is small beside the batch.
DEFAULT_BATCH = {"fmu": 500, "fmpy": 2, "native": 500}


# --------------------------------------------------------------------------------------------
# The study file
# --------------------------------------------------------------------------------------------

class StudyError(Exception):
    """A mistake in the study file, reported as `file:line: message`."""


def _line_of(text: str, table: str | None, key: str | None = None) -> int | None:
    """Line (1-based) of `key` in `[table]` (None: top level), or of the table's header."""
    current = None
    header = None
    key_re = re.compile(r'^\s*(?:"%s"|\'%s\'|%s)\s*=' % ((re.escape(key),) * 3)) if key else None
    for number, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        m = re.match(r"^\[\s*([^\]]+?)\s*\]\s*(#.*)?$", stripped)
        if m:
            current = m.group(1).replace('"', "").replace("'", "")
            if current == table and header is None:
                header = number
            continue
        if key_re and current == table and key_re.match(line):
            return number
    return header


@dataclass
class Param:
    """One varied parameter: a distribution or a grid."""

    name: str
    kind: str  # "grid" or a distribution name
    spec: dict
    integer: bool
    values: list = field(default_factory=list)  # grid values

    def draw(self, rng: np.random.Generator):
        s = self.spec
        low, high = s["low"], s["high"]
        for _ in range(10_000):
            if self.kind == "uniform":
                x = rng.uniform(low, high)
            elif self.kind == "normal":
                x = rng.normal(s["mean"], s["std"])
            else:
                x = rng.lognormal(math.log(s["median"]), s["sigma"])
            if low <= x <= high:  # truncated by rejection
                return int(round(x)) if self.integer else float(x)
        raise RuntimeError(f"{self.name}: no draw within [{low}, {high}] in 10000 tries")


@dataclass
class Study:
    path: Path
    text: str
    name: str
    seed: int
    samples: int
    controllers: list
    scenarios: dict  # name -> {"setpoint", "stop_time", "road": {...}}
    voltage_limits: list  # math.inf = unsaturated
    fixed: dict  # FMU variable name -> value
    params: list  # [Param]
    fmus: dict  # role -> Path
    variables: dict = field(default_factory=dict)  # role -> {name: type}
    master: str = "gauss-seidel"  # the coupling: "gauss-seidel" or "jacobi"
    report: Path | None = None  # a script the study names, run on DIR after the summary

    @property
    def grid(self):
        return [p for p in self.params if p.kind == "grid"]

    @property
    def random(self):
        return [p for p in self.params if p.kind != "grid"]

    @property
    def combos(self):
        # Computed once: case() reads it for every case.
        cached = self.__dict__.get("_combos")
        if cached is None:
            grids = [[(p.name, v) for v in p.values] for p in self.grid]
            cached = self.__dict__["_combos"] = [
                (scenario, limit, dict(g), controller)
                for scenario, limit, *g, controller in itertools.product(
                    self.scenarios, self.voltage_limits, *grids, self.controllers)
            ]
        return cached

    def _drawn(self, sample: int) -> dict:
        """The random parameters of `sample` (the last sample's kept: its cases come together)."""
        last = self.__dict__.get("_last_drawn")
        if last is None or last[0] != sample:
            rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(sample,)))
            last = self.__dict__["_last_drawn"] = (sample, {p.name: p.draw(rng) for p in self.random})
        return last[1]

    @property
    def total(self) -> int:
        return self.samples * len(self.combos)

    @property
    def digest(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()

    def case(self, n: int) -> dict:
        """Everything case n sets, from the seed and n alone."""
        combos = self.combos
        sample, (scenario, limit, grid, controller) = divmod(n, len(combos))[0], combos[n % len(combos)]
        drawn = self._drawn(sample)
        sc = self.scenarios[scenario]
        static, overlap = self._static(n % len(combos))
        if overlap:  # a drawn parameter also set by the scenario or [set]: merged in that order
            values = dict(static["unfiltered"])
            values.update(drawn)
            values = self._for_controller(values, controller)
        else:  # the same dict, from the parts kept for the combination and the sample
            values = dict(static["values"])
            values.update(self._drawn_for(sample, controller))
        return {
            "case": n, "sample": sample, "controller": controller, "scenario": scenario,
            "voltage_limit": limit, "setpoint": sc["setpoint"], "stop_time": sc["stop_time"],
            "values": values, "params": {**grid, **drawn}, "master": self.master,
        }

    def _for_controller(self, values: dict, controller: str) -> dict:
        """controller.X applies to the controllers that have X."""
        ctrl_vars = self.variables[controller.lower()]
        return {k: v for k, v in values.items() if not k.startswith("controller.") or k[11:] in ctrl_vars}

    def _static(self, combo: int):
        """The values of combination `combo` that do not depend on the sample (scenario, limit,
        [set], grid), for its controller, and whether a random parameter overlaps them."""
        cache = self.__dict__.setdefault("_static_parts", {})
        if combo not in cache:
            scenario, limit, grid, controller = self.combos[combo]
            values = {f"road.{k}": v for k, v in self.scenarios[scenario]["road"].items()}
            if math.isfinite(limit):
                values.update({"controller.limit_voltage": True, "controller.voltage_limit": limit})
            values.update(self.fixed)
            values.update(grid)
            overlap = any(p.name in values for p in self.random)
            cache[combo] = ({"unfiltered": values, "values": self._for_controller(values, controller)}, overlap)
        return cache[combo]

    def _drawn_for(self, sample: int, controller: str) -> dict:
        cache = self.__dict__.setdefault("_drawn_for_cache", {})
        key = (sample, controller)
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            cache[key] = self._for_controller(self._drawn(sample), controller)
        return cache[key]


def _model_variables(path: Path) -> dict:
    from fmpy import read_model_description
    md = read_model_description(str(path))
    return {v.name: v for v in md.modelVariables}


def load_study(path: Path, fmu_dir: Path, engine: str = "fmu") -> Study:
    """Reads and checks the whole study; raises StudyError with file and line."""
    path = Path(path)
    text = path.read_text()

    def fail(message, table=None, key=None):
        line = _line_of(text, table, key)
        raise StudyError(f"{path}:{line or 1}: {message}")

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        found = re.search(r"line (\d+)", str(e))
        line = int(found.group(1)) if found else max(len(text.splitlines()), 1)
        raise StudyError(f"{path}:{line}: not valid TOML: {e}") from None
    for key in data:
        if key not in TOP_LEVEL:
            close = difflib.get_close_matches(key, TOP_LEVEL, 1)
            fail(f"unknown key {key!r}" + (f" (did you mean {close[0]!r}?)" if close else ""), None, key)

    def integer(key, minimum):
        value = data.get(key)
        if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
            fail(f"{key} must be an integer >= {minimum}", None, key)
        return value

    seed, samples = integer("seed", 0), integer("samples", 1)
    controllers = data.get("controllers", ["ADRC", "PID"])
    if not isinstance(controllers, list) or not controllers:
        fail("controllers must be a non-empty list of ADRC, PID", None, "controllers")
    for c in controllers:
        if c not in CONTROLLER_FMUS:
            fail(f"unknown controller {c!r}: expected ADRC or PID", None, "controllers")

    # FMUs: ours, or the study's own (paths relative to the study file).
    fmus = {role: fmu_dir / f"{name}.fmu" for role, name in FMU_ROLES.items()}
    for role, value in data.get("fmus", {}).items():
        if role not in FMU_ROLES:
            fail(f"unknown FMU role {role!r}: expected one of {', '.join(FMU_ROLES)}", "fmus", role)
        p = Path(value)
        p = p if p.is_absolute() else path.parent / p
        if not p.is_file():
            fail(f"FMU {p} does not exist", "fmus", role)
        if engine == "native":
            fail("the native engine runs only the project's own models: use --engine fmu with [fmus]", "fmus", role)
        fmus[role] = p.resolve()
    roles = ["plant", "road"] + [c.lower() for c in controllers]
    for role in roles:
        if not fmus[role].is_file():
            raise StudyError(f"{path}: FMU {fmus[role]} not found (run `cargo xtask package`)")
    variables = {role: _model_variables(fmus[role]) for role in roles}
    plant_vars = variables["plant"]
    for name in PLANT_INPUTS + PLANT_OUTPUTS:
        want = "input" if name in PLANT_INPUTS else "output"
        if name not in plant_vars or plant_vars[name].causality != want:
            fail(f"the plant FMU {fmus['plant'].name} has no {want} {name!r} (the master needs "
                 f"inputs {', '.join(PLANT_INPUTS)} and outputs {', '.join(PLANT_OUTPUTS)})", "fmus", "plant")

    def variable(name, table, key):
        """The FMU variables `name` refers to (one per controller for controller.X)."""
        prefix, _, var = name.partition(".")
        if prefix not in ("plant", "controller", "road") or not var:
            fail(f"{name!r}: parameters are named plant.X, controller.X or road.X", table, key)
        owners = [c.lower() for c in controllers] if prefix == "controller" else [prefix]
        found = [variables[o][var] for o in owners if var in variables[o]]
        if not found:
            pool = set().union(*(variables[o] for o in owners))
            close = difflib.get_close_matches(var, pool, 1)
            fail(f"unknown variable {name!r} in {', '.join(fmus[o].name for o in owners)}"
                 + (f" (did you mean '{prefix}.{close[0]}'?)" if close else ""), table, key)
        for v in found:
            if v.causality != "parameter" or v.variability not in ("fixed", "tunable"):
                fail(f"{name!r} is not a parameter (causality {v.causality})", table, key)
        return found

    def check_value(name, found, value, table, key):
        for v in found:
            if v.type == "Boolean":
                if not isinstance(value, bool):
                    fail(f"{name} is Boolean: give true or false, not {value!r}", table, key)
            elif isinstance(value, bool) or not isinstance(value, (int, float)):
                fail(f"{name} is {v.type}: give a number, not {value!r}", table, key)
            elif v.type == "Integer" and value != int(value):
                fail(f"{name} is Integer: {value} is not a whole number", table, key)
            elif (v.min is not None and value < float(v.min)) or (v.max is not None and value > float(v.max)):
                fail(f"{name} = {value} is outside its range [{v.min}, {v.max}]", table, key)

    # Scenarios: built-in names or [scenario.NAME] tables.
    custom = data.get("scenario", {})
    names = data.get("scenarios", ["bump"])
    if not isinstance(names, list) or not names:
        fail("scenarios must be a non-empty list", None, "scenarios")
    scenarios = {}
    for sname in names:
        if sname in custom:
            table = f"scenario.{sname}"
            spec = dict(custom[sname])
            sc = {"setpoint": float(spec.pop("setpoint", 0.0)), "stop_time": float(spec.pop("stop_time", 1.0)), "road": {}}
            for key, value in spec.items():
                if not key.startswith("road."):
                    fail(f"scenario {sname}: {key!r} is not setpoint, stop_time or road.X", table, key)
                check_value(key, variable(key, table, key), value, table, key)
                sc["road"][key[5:]] = value
        elif sname in BUILTIN_SCENARIOS:
            sc = json.loads(json.dumps(BUILTIN_SCENARIOS[sname]))
        else:
            close = difflib.get_close_matches(sname, list(BUILTIN_SCENARIOS) + list(custom), 1)
            fail(f"unknown scenario {sname!r}: built in are {', '.join(BUILTIN_SCENARIOS)}, or define "
                 f"[scenario.{sname}]" + (f" (did you mean {close[0]!r}?)" if close else ""), None, "scenarios")
        if "stop_time" in data:
            sc["stop_time"] = data["stop_time"]
        scenarios[sname] = sc
    st = data.get("stop_time", 1.0)
    if isinstance(st, bool) or not isinstance(st, (int, float)) or not 0 < st <= 3600:
        fail("stop_time must be a number of seconds in (0, 3600]", None, "stop_time")

    limits = data.get("voltage_limits", [math.inf])
    if not isinstance(limits, list) or not limits:
        fail("voltage_limits must be a non-empty list of volts (inf: unsaturated)", None, "voltage_limits")
    for v in limits:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            fail(f"voltage limit {v!r} must be > 0 V (inf: unsaturated)", None, "voltage_limits")
    limits = [float(v) for v in limits]

    fixed = {}
    for name, value in data.get("set", {}).items():
        check_value(name, variable(name, "set", name), value, "set", name)
        fixed[name] = value

    params = []
    for name, spec in data.get("parameters", {}).items():
        table, key = "parameters", name
        found = variable(name, table, key)
        if not isinstance(spec, dict):
            fail(f"{name}: give {{ distribution = ..., low = ..., high = ... }} or {{ grid = [...] }}", table, key)
        integer_var = all(v.type == "Integer" for v in found)
        if "grid" in spec:
            extra = set(spec) - {"grid"}
            if extra:
                fail(f"{name}: a grid takes only 'grid', not {', '.join(sorted(extra))}", table, key)
            values = spec["grid"]
            if not isinstance(values, list) or not values:
                fail(f"{name}: the grid is empty", table, key)
            for v in values:
                check_value(name, found, v, table, key)
            params.append(Param(name, "grid", spec, integer_var, list(values)))
            continue
        kind = spec.get("distribution")
        if kind not in DISTRIBUTIONS:
            close = difflib.get_close_matches(str(kind), DISTRIBUTIONS, 1)
            fail(f"{name}: unknown distribution {kind!r}: expected {', '.join(DISTRIBUTIONS)} or a grid"
                 + (f" (did you mean {close[0]!r}?)" if close else ""), table, key)
        wanted = DISTRIBUTIONS[kind]
        for k in spec:
            if k != "distribution" and k not in wanted:
                fail(f"{name}: {kind} takes {', '.join(wanted)}, not {k!r}", table, key)
        for k in wanted:
            v = spec.get(k)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                fail(f"{name}: {kind} needs a finite number {k}", table, key)
        if any(v.type == "Boolean" for v in found):
            fail(f"{name} is Boolean: use a grid", table, key)
        low, high = spec["low"], spec["high"]
        declared_min = min((float(v.min) for v in found if v.min is not None), default=0.0)
        if low < min(declared_min, 0.0) or low < 0 and declared_min >= 0:
            fail(f"{name}: negative bound low = {low} (the parameter must be >= {max(declared_min, 0.0):g})", table, key)
        if not low < high:
            fail(f"{name}: low = {low} must be below high = {high}", table, key)
        check_value(name, found, low if not integer_var else round(low), table, key)
        check_value(name, found, high if not integer_var else round(high), table, key)
        if kind == "normal" and not spec["std"] > 0:
            fail(f"{name}: std must be > 0", table, key)
        if kind == "lognormal" and not (spec["median"] > 0 and spec["sigma"] > 0 and low > 0):
            fail(f"{name}: lognormal needs median > 0, sigma > 0 and low > 0", table, key)
        params.append(Param(name, kind, dict(spec), integer_var))
    master = data.get("master", "gauss-seidel")
    if master not in MASTERS:
        fail(f"master = {master!r}: expected one of {', '.join(map(repr, MASTERS))}", None, "master")
    if engine == "native" and master != "gauss-seidel":
        fail("the native engine is the Gauss-Seidel loop: use --engine fmu for a Jacobi study", None, "master")
    report = data.get("report")
    if report is not None and not (isinstance(report, str) and (PROJECT_ROOT / report).is_file()):
        fail(f"report = {report!r}: expected a Python script's path from the project's root", None, "report")
    # The native engine knows the project's variables only by the FMUs' names; the checks above
    # used the same model descriptions, so every name is one it knows.
    return Study(path, text, data.get("name", path.stem), seed, samples, controllers, scenarios, limits,
                 fixed, params, fmus, {role: {n: v.type for n, v in vs.items()} for role, vs in variables.items()},
                 master, PROJECT_ROOT / report if report else None)


# --------------------------------------------------------------------------------------------
# Engines: run a batch of cases in a worker process; never raise for one case
# --------------------------------------------------------------------------------------------

class FmuCallError(Exception):
    pass


_LOG: dict = {}  # instance name -> messages of status discard or worse, this process
_CALLBACKS = []


def _callbacks():
    """One callbacks struct per process: fmpy's native logger proxy (which formats the FMU's
    variadic messages) has a single process-wide target."""
    if not _CALLBACKS:
        from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, defaultCallbacks

        def logger(component, instance, status, category, message):
            if status >= 2:
                name = instance.decode("utf-8", "replace") if instance else ""
                _LOG.setdefault(name, []).append(message.decode("utf-8", "replace") if message else "")

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = defaultCallbacks.allocateMemory
        cb.freeMemory = defaultCallbacks.freeMemory
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(ctypes.byref(cb))
        _CALLBACKS.append((cb, logger))
    return _CALLBACKS[0][0]


class _Instance:
    """One FMU loaded once per worker process, reused across cases with fmi2Reset."""

    def __init__(self, path: str, role: str):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        self.role = role
        self.md = read_model_description(path)
        self.unzip = extract(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages = _LOG.setdefault(role, [])
        self.callbacks = _callbacks()
        self._FMU2Slave = FMU2Slave
        self._instantiate()

    def _instantiate(self):
        self.slave = self._FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                                     modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.role)
        self.slave.instantiate(callbacks=self.callbacks)
        self.fresh = True
        f = self.slave._functions
        self.get_real, self.set_real, self.do_step = f["fmi2GetReal"], f["fmi2SetReal"], f["fmi2DoStep"]
        self.c = self.slave.component

    def vr(self, *names):
        return (ctypes.c_uint * len(names))(*(self.vars[n].valueReference for n in names))

    def error(self, what: str) -> FmuCallError:
        detail = "; ".join(self.messages) or "no message"
        return FmuCallError(f"{self.md.modelName}: {what}: {detail}")

    def start(self, values: dict):
        if not self.fresh:
            try:
                self.slave.reset()
            except Exception:  # noqa: BLE001 - an instance in error state is replaced
                self._instantiate()
        self.fresh = False
        self.messages.clear()
        try:
            self.slave.setupExperiment(startTime=0.0)
            self.slave.enterInitializationMode()
            for name, value in values.items():
                v = self.vars[name]
                if v.type == "Boolean":
                    self.slave.setBoolean([v.valueReference], [bool(value)])
                elif v.type == "Integer":
                    self.slave.setInteger([v.valueReference], [int(value)])
                else:
                    self.slave.setReal([v.valueReference], [float(value)])
            self.slave.exitInitializationMode()
        except Exception as e:  # noqa: BLE001
            raise self.error(str(e)) from None


_WORKER_FMUS: dict = {}


def _instances(fmus: dict, controller: str):
    key = tuple(sorted(fmus.items()))
    loaded = _WORKER_FMUS.setdefault(key, {})
    role = controller.lower()
    for r in ("road", role, "plant"):
        if r not in loaded:
            loaded[r] = _Instance(fmus[r], r)
    return loaded["road"], loaded[role], loaded["plant"]


def _fmu_case(case: dict, fmus: dict) -> dict:
    from cosim import Trace, metrics
    road, ctrl, plant = _instances(fmus, case["controller"])
    by_role = {"road": {}, "controller": {}, "plant": {}}
    for name, value in case["values"].items():
        prefix, _, var = name.partition(".")
        by_role[prefix][var] = value
    h = float(by_role["controller"].get("sample_time", 0.001))
    road.start(by_role["road"])
    ctrl.start(by_role["controller"])
    plant.start(by_role["plant"])
    n = round(case["stop_time"] / h)
    road_vr, plant_road_vr, plant_volt_vr = road.vr("road_height"), plant.vr("road_height"), plant.vr("voltage")
    out_vr = plant.vr(*PLANT_OUTPUTS)
    # The controller reads the plant's sensor where the plant has one (VcmQuarterCar's
    # measured_displacement: the body displacement itself unless the study sets plant.sensor_*),
    # else the body displacement.
    sensed_vr = plant.vr("measured_displacement") if "measured_displacement" in plant.vars else None
    ctrl_in_vr, ctrl_out_vr = ctrl.vr("reference", "measured_displacement"), ctrl.vr("voltage")
    xr, u, inputs, out = (ctypes.c_double * 1)(), (ctypes.c_double * 1)(), (ctypes.c_double * 2)(), (ctypes.c_double * 5)()
    sensed, previous = (ctypes.c_double * 1)(), (ctypes.c_double * 1)()
    # Jacobi: the plant gets the command from before the controller's step (one sample later).
    jacobi = case.get("master") == "jacobi"
    inputs[0] = case["setpoint"]
    cols = [[] for _ in PLANT_OUTPUTS]
    volts = []
    rg, ps, pg, cs, cd, cg, pd, rd = (road.get_real, plant.set_real, plant.get_real, ctrl.set_real, ctrl.do_step,
                                      ctrl.get_real, plant.do_step, road.do_step)
    rc, pc, cc = road.c, plant.c, ctrl.c
    for k in range(n + 1):
        t = k * h
        status = rg(rc, road_vr, 1, xr) | ps(pc, plant_road_vr, 1, xr) | pg(pc, out_vr, 5, out)
        if sensed_vr is None:
            inputs[1] = out[0]
        else:
            status |= pg(pc, sensed_vr, 1, sensed)
            inputs[1] = sensed[0]
        if jacobi:
            status |= cg(cc, ctrl_out_vr, 1, previous)
        status |= cs(cc, ctrl_in_vr, 2, inputs)
        if cd(cc, t, h, 1) > 1:
            raise ctrl.error(f"fmi2DoStep at t = {t:g} s failed")
        status |= cg(cc, ctrl_out_vr, 1, u)
        for i in range(5):
            cols[i].append(out[i])
        volts.append(u[0])
        if k < n:
            status |= ps(pc, plant_volt_vr, 1, previous if jacobi else u)
            if pd(pc, t, h, 1) > 1:
                raise plant.error(f"fmi2DoStep at t = {t:g} s failed")
            if rd(rc, t, h, 1) > 1:
                raise road.error(f"fmi2DoStep at t = {t:g} s failed")
        if status > 1:
            raise FmuCallError(f"a get/set call failed at t = {t:g} s: "
                               + "; ".join(road.messages + ctrl.messages + plant.messages))
    trace = Trace(time=np.arange(n + 1) * h, setpoint=case["setpoint"], road_height=np.zeros(0),
                  voltage=np.array(volts), plant={name: np.array(c) for name, c in zip(PLANT_OUTPUTS, cols)})
    return metrics(trace)


def _native_line(case: dict) -> str:
    """The case as `sweep_cases` and `cosim_master` read it (every number round-trips)."""
    def text(v):
        return ("true" if v else "false") if isinstance(v, bool) else repr(v)
    tokens = [f"case={case['case']}", f"controller={case['controller']}", f"setpoint={case['setpoint']!r}",
              f"stop_time={case['stop_time']!r}"] + [f"{k}={text(v)}" for k, v in case["values"].items()]
    if case.get("master", "gauss-seidel") != "gauss-seidel":
        tokens.append(f"master={case['master']}")
    return " ".join(tokens)


class _Master:
    """A `cosim_master` process of this worker: started once, fed batch after batch; restarted
    after a case that crashed it or ran past the time limit."""

    def __init__(self, binary: str, fmus: dict):
        self.args = [binary] + [f"{role}={fmus[role]}" for role in ("road", "adrc", "pid", "plant")]
        self.proc = None

    def _start(self):
        import tempfile
        self.stderr = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(self.args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.stderr,
                                     bufsize=0)
        self.buffer = b""
        self.answered = 0  # lines this process answered

    def _stop(self):
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()
            self.proc = None

    def _death(self) -> str:
        self.proc.wait()
        self.stderr.seek(0)
        text = self.stderr.read().decode("utf-8", "replace").strip()
        return f"cosim_master exited with {self.proc.returncode}" + (f": {text}" if text else "")

    _ENDED = object()  # what `_line` returns when the process closed its output

    def _line(self, timeout: float):
        """The next output line, None at a timeout, or `_ENDED` at the process's end (told apart
        by the pipe, not by `poll`: a process that closed its output may not be reaped yet)."""
        import select
        fd = self.proc.stdout.fileno()
        deadline = time.monotonic() + timeout
        while b"\n" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                return None
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                return self._ENDED
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return line

    def run(self, lines: list, timeout: float) -> list:
        """One (result, seconds) per line, in order; a result is the master's JSON, or a failure."""
        import threading
        out, i = [], 0
        while i < len(lines):
            if self.proc is None or self.proc.poll() is not None:
                self._start()
            pending = lines[i:]

            def feed(proc=self.proc, pending=pending):
                try:
                    proc.stdin.write(("\n".join(pending) + "\n").encode())
                except (BrokenPipeError, OSError):
                    pass  # the process was stopped; its cases are redone or recorded

            writer = threading.Thread(target=feed, daemon=True)
            writer.start()
            while i < len(lines):
                started = time.perf_counter()
                line = self._line(timeout)
                seconds = time.perf_counter() - started
                if line is not None and line is not self._ENDED:
                    out.append((json.loads(line), seconds))
                    self.answered += 1
                    i += 1
                    continue
                if line is None:  # still running: the case is past its time
                    self._stop()
                    out.append(({"status": "failed", "error": f"timed out after {timeout:g} s"}, seconds))
                    i += 1
                    break
                error, code = self._death(), self.proc.returncode
                self.proc = None
                if self.answered == 0 and code == 2:  # it could not start (an FMU that does not load): every case
                    out += [({"status": "failed", "error": error}, 0.0) for _ in lines[i:]]
                    return out
                out.append(({"status": "failed", "error": f"the case crashed the master: {error}"}, seconds))
                i += 1
                break
            writer.join()
        return out


_MASTERS: dict = {}


SHIPPED = "shipped:"  # a path in a task's config that names a file shipped to the workers


try:  # the plugin's base class; dask is needed only to run on a cluster
    from distributed.diagnostics.plugin import WorkerPlugin as _WorkerPlugin
except ImportError:  # pragma: no cover
    _WorkerPlugin = object


class _ShipFiles(_WorkerPlugin):
    """A dask worker plugin that writes files sent from the client into the worker's local
    directory, on every worker, those that join later too: the FMUs and the master reach an
    existing cluster's workers without a shared file system."""

    def __init__(self, files: dict):
        self.files = files  # shipped name -> (bytes, executable)
        self.name = "vcm-sweep-files-" + hashlib.sha256("\n".join(sorted(files)).encode()).hexdigest()[:12]

    def setup(self, worker):
        for name, (data, executable) in self.files.items():
            path = Path(worker.local_directory) / name
            if not path.exists():
                tmp = path.with_suffix(path.suffix + ".tmp")
                tmp.write_bytes(data)
                tmp.chmod(0o755 if executable else 0o644)
                tmp.replace(path)



def _ship(client, config: dict) -> dict:
    """Sends the config's FMUs and master to every worker of `client`'s cluster; returns the
    config with their paths replaced by shipped names (content-addressed: two files of one name
    do not collide, and an unchanged file is not written twice)."""
    files, shipped = {}, dict(config, fmus=dict(config["fmus"]))

    def add(path: str, executable: bool) -> str:
        data = Path(path).read_bytes()
        name = f"{hashlib.sha256(data).hexdigest()[:16]}-{Path(path).name}"
        files[name] = (data, executable)
        return SHIPPED + name

    for role, path in config["fmus"].items():
        shipped["fmus"][role] = add(path, False)
    if "master_bin" in config:
        shipped["master_bin"] = add(config["master_bin"], True)
    if "native_bin" in config:
        shipped["native_bin"] = add(config["native_bin"], True)
    client.register_plugin(_ShipFiles(files))
    return shipped


def _local(config: dict) -> dict:
    """The config with shipped names resolved in this worker's local directory."""
    def resolve(path: str) -> str:
        if not path.startswith(SHIPPED):
            return path
        from distributed import get_worker
        return str(Path(get_worker().local_directory) / path[len(SHIPPED):])

    local = dict(config, fmus={role: resolve(p) for role, p in config["fmus"].items()})
    for key in ("master_bin", "native_bin"):
        if key in local:
            local[key] = resolve(local[key])
    return local


def run_cases(engine: str, config: dict, study: Study, numbers: list) -> list:
    """Runs the cases numbered `numbers` of `study` in this process (the worker builds them: a
    task carries case numbers, not cases); returns one row dict per case."""
    return run_batch(engine, _local(config), [study.case(n) for n in numbers])


def run_batch(engine: str, config: dict, cases: list) -> list:
    """Runs `cases` in this process; returns one row dict per case. Never raises for a case."""
    if os.environ.get("SWEEP_TEST_FAIL_CASES"):
        # Test hook: these case numbers kill the worker process the first time they run.
        marker = Path(os.environ["SWEEP_TEST_MARKER"])
        for c in cases:
            if str(c["case"]) in os.environ["SWEEP_TEST_FAIL_CASES"].split(",") and not marker.exists():
                marker.write_text(str(os.getpid()))
                os._exit(1)
    rows = []
    if engine == "fmu":
        fmus = config["fmus"]
        key = (config["master_bin"], tuple(sorted(fmus.items())))
        master = _MASTERS.get(key) or _MASTERS.setdefault(key, _Master(config["master_bin"], fmus))
        for c, (r, seconds) in zip(cases, master.run([_native_line(c) for c in cases], config["case_timeout"])):
            rows.append(_row(c, r.get("metrics", {}), r["status"], r.get("error", ""), engine, seconds))
        return rows
    if engine == "native":
        start = time.perf_counter()
        try:
            proc = subprocess.run([config["native_bin"]], input="\n".join(_native_line(c) for c in cases) + "\n",
                                  capture_output=True, text=True, check=False)
            results = {r["case"]: r for r in map(json.loads, proc.stdout.splitlines())}
            error = proc.stderr.strip() or f"sweep_cases exited with {proc.returncode}"
        except OSError as e:
            results, error = {}, str(e)
        seconds = (time.perf_counter() - start) / max(len(cases), 1)
        for c in cases:
            r = results.get(c["case"], {"status": "failed", "error": error})
            rows.append(_row(c, r.get("metrics", {}), r["status"], r.get("error", ""), engine, seconds))
        return rows
    for c in cases:  # the fmpy engine
        start = time.perf_counter()
        try:
            m, status, error = _fmu_case(c, config["fmus"]), "ok", ""
        except Exception as e:  # noqa: BLE001 - a failing case is recorded, not fatal
            m, status, error = {}, "failed", f"{type(e).__name__}: {e}"
        rows.append(_row(c, m, status, error, engine, time.perf_counter() - start))
    return rows


def _row(case, m, status, error, engine, seconds):
    row = {"case": case["case"], "sample": case["sample"], "controller": case["controller"],
           "scenario": case["scenario"], "voltage_limit": case["voltage_limit"]}
    row.update(case["params"])
    row.update({k: m.get(k) for k in METRICS})
    row.update(status=status, error=error.replace("\n", " "), engine=engine, seconds=round(seconds, 6))
    return row


# --------------------------------------------------------------------------------------------
# Results store: one row per finished case, resumable
# --------------------------------------------------------------------------------------------

def columns(study: Study) -> list:
    return (["case", "sample", "controller", "scenario", "voltage_limit"] + [p.name for p in study.params]
            + list(METRICS) + ["status", "error", "engine", "seconds"])


class _Done:
    """Which cases are finished: one bit per case, so the client's memory does not grow with the
    study (a million cases: 125 kB)."""

    def __init__(self, total: int):
        self.bits = bytearray((total + 7) // 8)
        self.count = 0

    def __contains__(self, n: int) -> bool:
        return 0 <= n < 8 * len(self.bits) and bool(self.bits[n >> 3] >> (n & 7) & 1)

    def add(self, n: int) -> None:
        if n not in self:
            self.bits[n >> 3] |= 1 << (n & 7)
            self.count += 1

    def __len__(self) -> int:
        return self.count


FORMATS = ("csv", "parquet")
PARQUET_DIR = "results.parquet"
# Rows a Parquet part holds at most (one row group), and the longest a finished row waits in the
# client before it is written (a killed client loses at most these rows, which are redone).
PARQUET_ROWS, PARQUET_SECONDS = 20_000, 10.0


class Results:
    """The finished cases of a study in DIR, resumable: `results.csv` (one row per case, flushed
    and fsynced per batch) or, with `--format parquet`, the dataset `results.parquet/` (parts
    written whole and renamed into place, each one row group: a kill loses only unwritten
    rows, never a part)."""

    def __init__(self, out: Path, study: Study, engine: str, format: str = "csv"):
        if format not in FORMATS:
            raise StudyError(f"unknown results format {format!r}: expected csv or parquet")
        self.format = format
        self.path = out / ("results.csv" if format == "csv" else PARQUET_DIR)
        self.columns = columns(study)
        self.types = _column_types(study) if format == "parquet" else None
        out.mkdir(parents=True, exist_ok=True)
        manifest = out / "study.json"
        info = {"study": str(study.path), "sha256": study.digest, "cases": study.total, "columns": self.columns}
        if manifest.exists():
            old = json.loads(manifest.read_text())
            if old.get("sha256") != study.digest:
                raise StudyError(f"{out} holds results of another study ({old.get('study')}); "
                                 "use another --out or delete it")
        else:
            manifest.write_text(json.dumps(info, indent=1) + "\n")
            (out / "study.toml").write_text(study.text)
        other = out / ("results.csv" if format == "parquet" else PARQUET_DIR)
        if other.exists():
            raise StudyError(f"{out} holds {other.name}: resume it with --format {'csv' if format == 'parquet' else 'parquet'}")
        self.done = _Done(study.total)
        self.duplicates = 0
        if format == "csv":
            self._open_csv()
        else:
            self._open_parquet()

    def _seen(self, n: int):
        if n in self.done:
            self.duplicates += 1
        self.done.add(n)

    def _open_csv(self):
        if self.path.exists():
            with self.path.open("rb+") as f:
                data_end = f.seek(0, os.SEEK_END)
                if data_end:
                    f.seek(data_end - 1)
                    if f.read(1) != b"\n":  # a row cut short by a kill: redo that case
                        f.seek(0)
                        data = f.read()
                        f.seek(0)
                        f.truncate(data.rfind(b"\n") + 1)
            with self.path.open(newline="") as f:
                reader = csv.reader(f)
                header = next(reader, None)
                if header is not None and header != self.columns:
                    raise StudyError(f"{self.path}: columns differ from the study's")
                for row in reader:
                    self._seen(int(row[0]))
        new = not self.path.exists() or self.path.stat().st_size == 0
        self.file = self.path.open("a", newline="")
        self.writer = csv.writer(self.file)
        if new:
            self.writer.writerow(self.columns)
            self._sync()

    def _open_parquet(self):
        import pyarrow.parquet as pq
        self.path.mkdir(exist_ok=True)
        self.parts = 0
        for part in sorted(self.path.glob("part-*.parquet")):
            for n in pq.read_table(part, columns=["case"]).column("case").to_pylist():
                self._seen(n)
            self.parts = max(self.parts, int(part.stem.split("-")[1]) + 1)
        for tmp in self.path.glob("*.tmp"):  # a part a kill cut short: its rows are redone
            tmp.unlink()
        self.pending, self.since = {c: [] for c in self.columns}, time.monotonic()

    def _sync(self):
        self.file.flush()
        os.fsync(self.file.fileno())

    def write(self, rows: list) -> int:
        written = 0
        for row in rows:
            if row["case"] in self.done:
                continue
            if self.format == "csv":
                # The csv module writes None as "" and a float in shortest round-trip form (repr).
                self.writer.writerow([row.get(c) for c in self.columns])
            else:  # kept by column: a value per cell, no dict per row
                for c, values in self.pending.items():
                    values.append(row.get(c))
            self.done.add(row["case"])
            written += 1
        if self.format == "csv":
            self._sync()
        elif len(self.pending["case"]) >= PARQUET_ROWS or time.monotonic() - self.since > PARQUET_SECONDS:
            self._flush_parquet()
        return written

    def _flush_parquet(self):
        import pyarrow as pa
        import pyarrow.parquet as pq
        self.since = time.monotonic()
        rows = len(self.pending["case"])
        if not rows:
            return
        schema = pa.schema([(c, self.types[c]) for c in self.columns])
        table = pa.table({c: pa.array(self.pending[c], type=self.types[c]) for c in self.columns}, schema=schema)
        part = self.path / f"part-{self.parts:06d}.parquet"
        tmp = part.with_suffix(".tmp")
        with tmp.open("wb") as f:
            pq.write_table(table, f, row_group_size=rows)
            f.flush()
            os.fsync(f.fileno())
        tmp.replace(part)
        self.parts += 1
        self.pending = {c: [] for c in self.columns}

    def close(self):
        if self.format == "csv":
            self.file.close()
        else:
            self._flush_parquet()


def _column_types(study: Study) -> dict:
    """The Parquet type of each results column."""
    import pyarrow as pa
    types = {c: pa.float64() for c in columns(study)}
    types.update(case=pa.int64(), sample=pa.int64(), controller=pa.string(), scenario=pa.string(),
                 status=pa.string(), error=pa.string(), engine=pa.string())
    for p in study.params:
        if p.kind == "grid" and all(isinstance(v, bool) for v in p.values):
            types[p.name] = pa.bool_()
        elif p.integer:
            types[p.name] = pa.int64()
    return types


def read_results(path: Path) -> list:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


# --------------------------------------------------------------------------------------------
# Running
# --------------------------------------------------------------------------------------------

def _progress(total, initial, desc):
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, desc=desc, unit="case", smoothing=0.05, dynamic_ncols=True,
                file=sys.stderr, mininterval=0.5)


def run_study(study: Study, out: Path, engine: str = "fmu", workers: int | None = None,
              scheduler: str | None = None, batch: int | None = None, native_bin: Path | None = None,
              progress: bool = True, master_bin: Path | None = None, case_timeout: float = 60.0,
              format: str = "csv", on_progress=None) -> dict:
    """Runs every case of `study` not yet in `out`; returns counts and throughput.
    `on_progress(ran)`, if given, is called after each batch is written."""
    if engine not in ENGINES:
        raise StudyError(f"unknown engine {engine!r}: expected one of {', '.join(ENGINES)}")
    results = Results(out, study, engine, format)
    remaining = study.total - len(results.done)
    config = {"fmus": {k: str(v) for k, v in study.fmus.items()}, "case_timeout": float(case_timeout)}
    if engine == "native":
        native_bin = Path(native_bin or os.environ.get("SWEEP_NATIVE_BIN", PROJECT_ROOT / "target/release/sweep_cases"))
        if not native_bin.is_file():
            raise StudyError(f"native engine binary {native_bin} not found (cargo build --release --bin sweep_cases)")
        config["native_bin"] = str(native_bin)
    if engine == "fmu":
        master_bin = Path(master_bin or os.environ.get("SWEEP_MASTER_BIN", PROJECT_ROOT / "target/release/cosim_master"))
        if not master_bin.is_file():
            raise StudyError(f"co-simulation master {master_bin} not found (cargo build --release -p cosim_master)")
        config["master_bin"] = str(master_bin)
    batch = batch or DEFAULT_BATCH[engine]

    def batches():
        """The unfinished cases in batches, made as they are needed (a million cases are never
        all in memory)."""
        b = []
        for n in range(study.total):
            if n not in results.done:
                b.append(n)
                if len(b) == batch:
                    yield b
                    b = []
        if b:
            yield b

    bar = _progress(study.total, study.total - remaining, study.name) if progress else None
    started = time.perf_counter()
    info = {"cases": study.total, "skipped": study.total - remaining, "ran": 0, "workers": 0, "startup": 0.0}

    def take(rows):
        written = results.write(rows)
        info["ran"] += written
        if bar:
            bar.update(written)
        if on_progress:
            on_progress(info["ran"])

    cluster = client = None
    try:
        if workers == 0 and not scheduler:
            for b in list(batches()):
                take(run_cases(engine, config, study, b))
        else:
            from dask.distributed import Client, LocalCluster, as_completed
            if scheduler:
                client = Client(scheduler)
                client.upload_file(str(TOOLS / "cosim.py"))
                client.upload_file(str(TOOLS / "figures_of_merit.py"))  # sweep.py imports it
                client.upload_file(str(Path(__file__).resolve()))
                # The workers may not see the client's files: they get copies.
                config = _ship(client, config)
            else:
                n = workers or os.cpu_count() or 1
                cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=40)
                client = Client(cluster)
            info["workers"] = len(client.scheduler_info()["workers"])
            info["startup"] = time.perf_counter() - started
            # The study goes to every worker once; each task names its cases by number. A few
            # tasks per worker are in flight at a time, so the client's memory stays flat.
            shared = client.scatter(study, broadcast=True, hash=False)
            from distributed import KilledWorker
            pending = batches()
            batch_of = {}

            def submit():
                b = next(pending, None)
                if b is None:
                    return None
                future = client.submit(run_cases, engine, config, shared, b, pure=False,
                                       key=f"sweep-{study.digest[:8]}-{b[0]}")
                batch_of[future.key] = b
                return future

            window = 4 * max(info["workers"], 1)
            running = as_completed([f for f in (submit() for _ in range(window)) if f is not None])
            for future in running:
                b = batch_of.pop(future.key)
                try:
                    rows = future.result()
                except KilledWorker as e:  # the batch killed its workers repeatedly: record it
                    rows = [_row(study.case(n), {}, "failed", f"worker died running it ({e})", engine, 0.0) for n in b]
                future.release()
                take(rows)
                following = submit()
                if following is not None:
                    running.add(following)
    finally:
        if bar:
            bar.close()
        results.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    elapsed = time.perf_counter() - started
    running = elapsed - info["startup"]
    info.update(seconds=elapsed, rate=info["ran"] / running if running > 0 else 0.0,
                duplicates=results.duplicates)
    return info


# --------------------------------------------------------------------------------------------
# Summary: markdown table, worst cases, box plots
# --------------------------------------------------------------------------------------------

SUMMARY_METRICS = table_columns("peak_body_displacement", "peak_suspension_deflection", "rms_body_acceleration",
                                "overshoot", "settling_time_2", "peak_voltage", "peak_current")


def _f(v):
    return float(v) if v not in ("", None) else math.nan


STRING_COLUMNS = ("controller", "scenario", "status", "error", "engine")


def read_table(out: Path) -> dict:
    """The results of DIR as columns (numpy arrays; floats with NaN for a missing figure, the
    text columns as str), from results.csv or results.parquet/: a million rows in seconds."""
    import pyarrow as pa
    import pyarrow.compute as pc
    if (out / PARQUET_DIR).is_dir():
        import pyarrow.parquet as pq
        parts = sorted((out / PARQUET_DIR).glob("part-*.parquet"))
        table = pa.concat_tables([pq.read_table(p) for p in parts]) if parts else None
    else:
        import pyarrow.csv as pcsv
        path = out / "results.csv"
        header = path.open(newline="").readline().strip().split(",")
        types = {c: pa.string() for c in STRING_COLUMNS if c in header}
        table = pcsv.read_csv(path, convert_options=pcsv.ConvertOptions(column_types=types,
                                                                        strings_can_be_null=False))
    if table is None or table.num_rows == 0:
        return {}
    columns = {}
    for name in table.column_names:
        col = table.column(name)
        if name in STRING_COLUMNS:
            columns[name] = np.array(col.to_pylist(), dtype=object)
        elif pa.types.is_boolean(col.type):
            columns[name] = pc.cast(col, pa.float64()).to_numpy(zero_copy_only=False)
        elif pa.types.is_null(col.type):
            columns[name] = np.full(table.num_rows, np.nan)
        elif pa.types.is_integer(col.type) and col.null_count == 0:  # case, sample, integer parameters
            columns[name] = col.to_numpy(zero_copy_only=False).astype(np.int64)
        else:
            columns[name] = pc.cast(col, pa.float64()).to_numpy(zero_copy_only=False)
    return columns


def _rows_of(table: dict, mask) -> list:
    """Rows as results.csv holds them (text), for the parts of the summary that work per row."""
    def text(v):
        if isinstance(v, str):
            return v
        if isinstance(v, (float, np.floating)):
            return "" if math.isnan(v) else repr(float(v))
        return str(int(v))
    names = list(table)
    return [{k: text(table[k][i]) for k in names} for i in np.flatnonzero(mask)]


def summarize(out: Path) -> str:
    t = read_table(out)
    study_text = (out / "study.toml").read_text() if (out / "study.toml").exists() else ""
    n = len(t.get("case", []))
    params = [c for c in t if c.startswith(("plant.", "controller.", "road."))]
    empty = np.zeros(0, dtype=object)
    scen, lim, ctrl = t.get("scenario", empty), t.get("voltage_limit", np.zeros(0)), t.get("controller", empty)
    status = t.get("status", empty)
    ok = status == "ok"
    groups = sorted(set(zip(scen.tolist(), lim.tolist())), key=lambda g: (g[0], g[1]))
    lines = [f"# Sweep summary: {out.name}", "",
             f"{n} cases, {int(ok.sum())} ok, {n - int(ok.sum())} failed; engine(s) "
             f"{', '.join(sorted(set(t.get('engine', empty).tolist())))}. Median [5th, 95th percentile] and worst "
             "(largest) value; `limit` inf = unsaturated.", ""]

    def label(limit):
        return "none" if math.isinf(_f(limit)) else f"{_f(limit):g} V"

    member = {}  # (scenario, limit, controller) -> mask of its rows

    def of(scenario, limit, controller):
        key = (scenario, limit, controller)
        if key not in member:
            member[key] = (scen == scenario) & (lim == limit) & (ctrl == controller)
        return member[key]

    for metric, title, scale in SUMMARY_METRICS:
        table = []
        for scenario, limit in groups:
            cells = []
            for controller in ("ADRC", "PID"):
                v = t[metric][ok & of(scenario, limit, controller)] * scale
                v = v[np.isfinite(v)]
                cells.append("-" if v.size == 0 else
                             f"{np.median(v):.3g} [{np.percentile(v, 5):.3g}, {np.percentile(v, 95):.3g}], {v.max():.3g}")
            if any(c != "-" for c in cells):
                fails = {c: int(((status == "failed") & of(scenario, limit, c)).sum()) for c in ("ADRC", "PID")}
                table.append(f"| {scenario} | {label(limit)} | {cells[0]} | {cells[1]} | "
                             f"{fails['ADRC']} / {fails['PID']} |")
        if table:
            lines += [f"## {title}", "", "| scenario | limit | ADRC | PID | failed ADRC / PID |",
                      "|---|---|---|---|---|", *table, ""]

    # Paired: the same sampled parameters, ADRC against PID (per sample the last row of each).
    lines += ["## ADRC / PID on the same parameter set (paired by sample)", "",
              "| scenario | limit | metric | median ratio | ADRC better in |", "|---|---|---|---|---|"]

    def last_per_sample(mask, metric):
        idx = np.flatnonzero(mask)
        samples = t["sample"][idx]
        keep = np.unique(samples[::-1], return_index=True)[1]  # the last row of each sample
        chosen = idx[::-1][keep]
        return t["sample"][chosen], t[metric][chosen]

    for scenario, limit in groups:
        for metric in ("peak_body_displacement", "rms_body_acceleration", "peak_suspension_deflection"):
            sa, va = last_per_sample(ok & of(scenario, limit, "ADRC"), metric)
            sp, vp = last_per_sample(ok & of(scenario, limit, "PID"), metric)
            common, ia, ip = np.intersect1d(sa, sp, return_indices=True)
            a, p = va[ia], vp[ip]
            ratios = a[p > 0] / p[p > 0]
            if ratios.size:
                lines.append(f"| {scenario} | {label(limit)} | {metric} | {np.median(ratios):.3f} | "
                             f"{np.mean(ratios < 1) * 100:.0f} % of {ratios.size} |")
    lines.append("")

    lines += ["## Worst cases (largest peak body displacement per scenario and controller)", "",
              "| case | scenario | limit | controller | peak body [mm] | " + " | ".join(params) + " |",
              "|---|---|---|---|---|" + "---|" * len(params)]
    for scenario, limit in groups:
        for controller in ("ADRC", "PID"):
            idx = np.flatnonzero(ok & of(scenario, limit, controller))
            for i in idx[np.argsort(-t["peak_body_displacement"][idx], kind="stable")[:2]]:
                lines.append(f"| {t['case'][i]} | {scenario} | {label(limit)} | {controller} | "
                             f"{t['peak_body_displacement'][i] * 1e3:.3f} | "
                             + " | ".join(f"{t[p][i]:.4g}" for p in params) + " |")
    failed = np.flatnonzero(status != "ok")
    if failed.size:
        lines += ["", "## Failed cases (first 20)", "", "| case | scenario | limit | controller | error |",
                  "|---|---|---|---|---|"]
        for i in failed[:20]:
            lines.append(f"| {t['case'][i]} | {scen[i]} | {label(lim[i])} | {ctrl[i]} | {t['error'][i][:200]} |")
    lines.append("")
    grid_lines, grid_pictures = _grid_section(out, t, ok, study_text, label)
    lines += grid_lines
    pictures = grid_pictures + _plots(out, t, ok, of, groups, label)
    if pictures:
        lines += ["## Distributions", ""] + [f"![{p}]({p})" for p in pictures] + [""]
    if study_text:
        lines += ["## Study", "", "```toml", study_text.rstrip(), "```", ""]
    text = "\n".join(lines)
    (out / "summary.md").write_text(text)
    return text


def _grid_names(study_text: str) -> list:
    """The study's grid parameters, in its order (none for a study without one)."""
    if not study_text:
        return []
    parameters = tomllib.loads(study_text).get("parameters", {})
    return [name for name, spec in parameters.items() if isinstance(spec, dict) and "grid" in spec]


GRID_METRICS = (("peak_body_displacement", "peak body [mm]", 1e3), ("peak_voltage", "peak voltage [V]", 1.0))


def _grid_section(out, table, ok_mask, study_text, label):
    """Per grid point: the medians of ADRC and PID and the median of their paired ratio (the same
    sample and grid point), and a plot of the peak-body ratio against the first grid parameter."""
    grid = _grid_names(study_text)
    if not grid:
        return [], []
    ok = _rows_of(table, ok_mask)  # a grid study is small: per row, as the CSV holds it
    key = lambda r: (r["scenario"], r["voltage_limit"], *(r[g] for g in grid))
    points = sorted({key(r) for r in ok}, key=lambda k: (k[0], _f(k[1]), *(_f(v) for v in k[2:])))
    by = {(key(r), r["sample"], r["controller"]): r for r in ok}
    header = "| scenario | limit | " + " | ".join(grid) + " | " + " | ".join(
        f"ADRC {t} | PID {t} | ADRC/PID" for _, t, _ in GRID_METRICS) + " |"
    lines = ["## ADRC / PID at each grid point (medians; the ratio paired by sample)", "", header,
             "|---|---|" + "---|" * (len(grid) + 3 * len(GRID_METRICS))]
    ratio_of = {}
    for point in points:
        samples = sorted({s for (k, s, c) in by if k == point})
        cells = []
        for metric, _, scale in GRID_METRICS:
            adrc = [_f(by[point, s, "ADRC"][metric]) for s in samples if (point, s, "ADRC") in by]
            pid = [_f(by[point, s, "PID"][metric]) for s in samples if (point, s, "PID") in by]
            ratios = [_f(by[point, s, "ADRC"][metric]) / _f(by[point, s, "PID"][metric]) for s in samples
                      if (point, s, "ADRC") in by and (point, s, "PID") in by and _f(by[point, s, "PID"][metric]) > 0]
            median = lambda v: float(np.median(v)) if v else math.nan
            cells += [f"{median(adrc) * scale:.4g}", f"{median(pid) * scale:.4g}", f"{median(ratios):.3g}"]
            if metric == "peak_body_displacement":
                ratio_of[point] = median(ratios)
        lines.append(f"| {point[0]} | {label(point[1])} | " + " | ".join(f"{_f(v):g}" for v in point[2:]) + " | "
                     + " | ".join(cells) + " |")
    lines.append("")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return lines, []
    fig, ax = plt.subplots(figsize=(9, 4.2))
    curves = sorted({(p[0], p[1], *p[3:]) for p in ratio_of}, key=str)
    short = lambda name: name.partition(".")[2]
    for curve in curves:
        xs = sorted((_f(p[2]), r) for p, r in ratio_of.items() if (p[0], p[1], *p[3:]) == curve)
        rest = ", ".join(f"{short(g)}={_f(v):g}" for g, v in zip(grid[1:], curve[2:]))
        ax.plot([x for x, _ in xs], [r for _, r in xs], marker="o",
                label=f"{curve[0]}, {label(curve[1])}" + (f", {rest}" if rest else ""))
    ax.set_xlabel(short(grid[0]))
    ax.set_ylabel("ADRC / PID peak body displacement")
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    name = "ratio_peak_body_displacement.png"
    fig.savefig(out / name, dpi=90, bbox_inches="tight")
    plt.close(fig)
    return lines, [name]


def _plots(out, table, ok, of, groups, label):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    names = []
    for metric, title, scale in SUMMARY_METRICS:
        data, ticks = [], []
        for scenario, limit in groups:
            pair = []
            for controller in ("ADRC", "PID"):
                v = table[metric][ok & of(scenario, limit, controller)] * scale
                pair.append(v[np.isfinite(v)])
            if all(p.size for p in pair):
                data.append(pair)
                ticks.append(f"{scenario}\n{label(limit)}")
        if not data:
            continue
        fig, ax = plt.subplots(figsize=(max(4, 1.8 * len(data)), 3.6))
        for i, pair in enumerate(data):
            for j, (v, color) in enumerate(zip(pair, ("tab:blue", "tab:orange"))):
                b = ax.boxplot([v], positions=[3 * i + j], widths=0.8, patch_artist=True, showfliers=True,
                               flierprops={"markersize": 2})
                b["boxes"][0].set_facecolor(color)
        ax.set_xticks([3 * i + 0.5 for i in range(len(data))], ticks)
        ax.set_ylabel(title)
        if metric in ("peak_body_displacement", "rms_body_acceleration", "peak_voltage", "peak_current"):
            ax.set_yscale("log")
        ax.legend([plt.Rectangle((0, 0), 1, 1, fc="tab:blue"), plt.Rectangle((0, 0), 1, 1, fc="tab:orange")],
                  ["ADRC", "PID"], fontsize=8)
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        name = f"box_{metric}.png"
        fig.savefig(out / name, dpi=90)
        plt.close(fig)
        names.append(name)
    return names


# --------------------------------------------------------------------------------------------

def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--workers", type=int, default=None,
                        help="LocalCluster worker processes (default: one per core; 0: serial, in this process)")
    parser.add_argument("--scheduler", help="address of an existing dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--engine", choices=ENGINES, default="fmu")
    parser.add_argument("--batch", type=int, default=None,
                        help="cases per task (default " + ", ".join(f"{n} {e}" for e, n in DEFAULT_BATCH.items()) + ")")
    parser.add_argument("--fmu-dir", type=Path, default=Path(os.environ.get("FMU_DIR", PROJECT_ROOT / "target/fmu")))
    parser.add_argument("--native-bin", type=Path, default=None)
    parser.add_argument("--master-bin", type=Path, default=None, help="the fmu engine's cosim_master")
    parser.add_argument("--format", choices=FORMATS, default="csv",
                        help="results.csv, or the Parquet dataset results.parquet/ (for large studies)")
    parser.add_argument("--case-timeout", type=float, default=60.0,
                        help="seconds a case may take in the fmu engine before it is recorded as failed")
    parser.add_argument("--summary-only", action="store_true", help="rewrite the summary of DIR and stop")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    try:
        if args.summary_only:
            summarize(args.out)
            print(f"sweep: wrote {args.out / 'summary.md'}")
            return 0
        study = load_study(args.study, args.fmu_dir, args.engine)
        print(f"sweep: {study.name}: {study.total} cases ({study.samples} samples x {len(study.combos)} "
              f"combinations), engine {args.engine}", file=sys.stderr)
        info = run_study(study, args.out, args.engine, args.workers, args.scheduler, args.batch, args.native_bin,
                         progress=not args.no_progress, master_bin=args.master_bin, case_timeout=args.case_timeout,
                         format=args.format)
    except StudyError as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\nsweep: interrupted; finished cases are in {args.out / 'results.csv'}; rerun the same command "
              "to resume", file=sys.stderr)
        return 130
    print(f"sweep: ran {info['ran']} cases ({info['skipped']} already done) in {info['seconds']:.1f} s "
          f"on {info['workers'] or 'no'} dask worker(s) ({info['startup']:.1f} s of it starting the cluster): "
          f"{info['rate']:.1f} cases/s", file=sys.stderr)
    summarize(args.out)
    print(f"sweep: results {args.out / 'results.csv'}, summary {args.out / 'summary.md'}", file=sys.stderr)
    if study.report:
        # The study's own report, from the table just written.
        return subprocess.run([sys.executable, str(study.report), str(args.out)]).returncode
    return 0


if __name__ == "__main__":
    # Run as the module `sweep` so that dask pickles run_batch by an importable name.
    sys.path.insert(0, str(TOOLS))
    import sweep

    sys.exit(sweep.main())
