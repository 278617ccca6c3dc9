"""FMU state (fmi2GetFMUstate ... fmi2DeSerializeFMUstate) of all four FMUs through fmpy.

A master uses FMU states to roll back (iterative coupling, step rejection) and to checkpoint a
run and resume it later, maybe elsewhere. Either is useful only if restoring is exact, so every
comparison here is bit for bit (float.hex of every Real output, so -0.0 and NaN count too):

- replay: get a state at t1, run to t2, set the state, run again: the same trace; and the same
  state, set in a second instance (by its serialized bytes, or directly by the first
  instance's handle), gives that trace too (the random road's heights to rounding, see
  `TO_ROUNDING`);
- separate processes: process A runs 0 -> t1 and writes the serialized state to a file; process
  B only instantiates, restores the state and steps t1 -> t2; its trace equals an uninterrupted
  0 -> t2 run in a third process, for each FMU and for the closed loop of tools/cosim.py (road,
  ADRC and plant, the bump scenario, three states saved and restored together);
- bad blobs (they come from disk): truncated, changed bytes, another format version, another
  FMU's state, empty, damage behind a valid checksum: fmi2Error with a message logged for that
  instance, and the instance unchanged (it steps exactly like a twin that never saw the blob);
- modes: states taken in Instantiated, InitializationMode and Terminated restore into those
  modes, with their call sequences;
- freed states: a freed handle (or one whose instance was freed) is refused with a message,
  not dereferenced.

The header checks follow the format documented in fmu/export/src/fmu_state/format.rs.
"""
import json
import math
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest
from cosim import CONTROLLERS, SAMPLE_TIME, SCENARIOS
from fmpy.fmi2 import fmi2FMUstate, fmi2OK

# fmpy's logger proxy is process-wide: use test_fmu_api's callbacks, messages and fixtures.
from test_fmu_api import CALLBACKS, FMUS, H, errors, expect_error, start
from test_fmu_api import clear_messages, unzipped  # noqa: F401  (fixtures)

K1, K2 = 250, 500  # t1 = 0.25 s and t2 = 0.5 s at H = 1 ms
LAST_SUCCESSFUL_TIME = 2  # fmi2StatusKind fmi2LastSuccessfulTime
STATE_CODES = {"Instantiated": 0, "InitializationMode": 1, "StepComplete": 2, "Terminated": 4}
SETTERS = {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean"}

# Parameters away from their start values, so a restored instance must take them from the state.
PARAMETERS = {
    "AdrcController": {"beta12": 1200.0},
    "PidController": {"kp": 1500.0, "limit_voltage": True, "voltage_limit": 400.0},
    "VcmQuarterCar": {"body_mass": 10.0, "paper_back_emf_sign": True},
    "RoadProfile": {"profile": 3, "seed": 7, "road_class": 5},  # the random road: rebuilt on restore
}


def _controller_inputs(k):
    return {"reference": 0.02 if k < 120 else 0.01, "measured_displacement": 0.004 * math.sin(0.03 * k)}


# Inputs set before the step from k*H, different at every step.
INPUTS = {
    "AdrcController": _controller_inputs,
    "PidController": _controller_inputs,
    "VcmQuarterCar": lambda k: {"voltage": 3.0 * math.sin(0.02 * k), "road_height": 0.01 * math.sin(0.05 * k)},
    "RoadProfile": lambda k: {},
}

# Whose state each FMU is offered as "another FMU's".
OTHER = {
    "AdrcController": "PidController",
    "PidController": "AdrcController",
    "VcmQuarterCar": "RoadProfile",
    "RoadProfile": "VcmQuarterCar",
}


# --- instances --------------------------------------------------------------------------------

LIVE = []  # every instance a test makes, freed after it


@pytest.fixture(autouse=True)
def free_instances():
    yield
    while LIVE:
        LIVE.pop().freeInstance()


def kept(fmu):
    LIVE.append(fmu)
    return fmu


def free(fmu):
    LIVE.remove(fmu)
    fmu.freeInstance()


def instantiated(u, instance):
    """Instantiated only: no setupExperiment, no initialisation."""
    fmu = kept(u.slave(instance))
    fmu.instantiate(callbacks=CALLBACKS)
    return fmu


def set_values(u, fmu, values):
    types = {v.name: v.type for v in u.md.modelVariables}
    for name, value in values.items():
        getattr(fmu, SETTERS[types[name]])([u.vr[name]], [value])


def initialising(u, instance):
    """In Initialization Mode from t = 0, with PARAMETERS set."""
    fmu = instantiated(u, instance)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    set_values(u, fmu, PARAMETERS[u.name])
    return fmu


def configured(u, instance):
    """Initialised from t = 0 with PARAMETERS."""
    fmu = initialising(u, instance)
    fmu.exitInitializationMode()
    return fmu


def with_defaults(u, instance):
    """Initialised from t = 0 with the start values."""
    return kept(start(u, instance))


def restore(fmu, blob):
    fmu.setFMUState(fmu.deserializeFMUState(blob))


def blob_at(u, instance, steps):
    """The serialized state of a configured instance after `steps` steps."""
    fmu = configured(u, instance)
    run(u, fmu, 0, steps)
    return fmu.serializeFMUState(fmu.getFMUState())


def blob_in_state(fmu, state):
    """The serialized state of `fmu`, checked to carry the code of the FMI state `state`."""
    blob = fmu.serializeFMUState(fmu.getFMUState())
    assert blob[state_code_offset(blob)] == STATE_CODES[state]
    return blob


# --- traces -----------------------------------------------------------------------------------


def real_outputs(u):
    return [v.valueReference for v in u.md.modelVariables if v.causality == "output" and v.type == "Real"]


def bits(values):
    return tuple(x.hex() for x in values)


def outputs_now(u, fmu):
    return bits(fmu.getReal(real_outputs(u)))


def run(u, fmu, first, last):
    """Steps k = first .. last-1 from k*H with INPUTS; the Real outputs after every step."""
    trace = []
    for k in range(first, last):
        inputs = INPUTS[u.name](k)
        if inputs:
            fmu.setReal([u.vr[n] for n in inputs], list(inputs.values()))
        fmu.doStep(k * H, H)
        trace.append(outputs_now(u, fmu))
    return trace


# RoadProfile here drives the random road, which it reads by rotating its harmonics step by
# step; a restored instance starts the rotations afresh, so after a restore its heights equal the
# uninterrupted run's to rounding (about 1e-16 m), not bit for bit (its documentation;
# fmu/road_profile/tests/random_road.rs compares them with the direct sum to 1e-12 m). Two
# restores of one state still agree bit for bit, and every state blob is compared bit for bit.
TO_ROUNDING = {"RoadProfile": 1e-12}


def assert_continues(name, trace, reference):
    """`trace`, run after a restore, is `reference`: bit for bit, or within TO_ROUNDING[name]."""
    tolerance = TO_ROUNDING.get(name)
    if tolerance is None:
        assert trace == reference
        return
    assert len(trace) == len(reference) and all(len(a) == len(b) for a, b in zip(trace, reference))
    worst = max(abs(float.fromhex(x) - float.fromhex(y)) for a, b in zip(trace, reference) for x, y in zip(a, b))
    assert worst <= tolerance, f"{name}: {worst:g} from the uninterrupted run"


def assert_meaningful(trace):
    """Finite everywhere and moving: a constant trace would make the comparisons vacuous."""
    assert trace
    bad = [x for row in trace for x in row if not math.isfinite(float.fromhex(x))]
    assert not bad, bad[:5]
    assert len(set(trace)) > len(trace) // 2, "the outputs hardly change"


# --- the serialized form ----------------------------------------------------------------------


def state_code_offset(blob):
    """Where the instance-state byte is: after the header and two texts (GUID, model name)."""
    at = 14
    for _ in range(2):
        (n,) = struct.unpack_from("<H", blob, at)
        at += 2 + n
    return at


def sealed(body):
    """`body` (a blob without its checksum) with its length field and checksum made right, so
    only the checks of the structure can find what is wrong inside."""
    b = bytearray(body)
    struct.pack_into("<I", b, 10, len(b) + 4)
    return bytes(b) + struct.pack("<I", zlib.crc32(b))


def patched(blob, offset, fmt, value):
    b = bytearray(blob)
    struct.pack_into(fmt, b, offset, value)
    return bytes(b)


def flipped(blob, offset):
    return patched(blob, offset, "B", blob[offset] ^ 0x5A)


def with_state_code(blob, code):
    return sealed(patched(blob[:-4], state_code_offset(blob), "B", code))


@pytest.mark.parametrize("name", FMUS)
def test_the_serialized_state_has_the_documented_layout(unzipped, name):
    u = unzipped[name]
    fmu = configured(u, name)
    run(u, fmu, 0, 10)
    state = fmu.getFMUState()
    blob = fmu.serializeFMUState(state)
    assert blob[:8] == b"FMI2SLVS"
    assert struct.unpack_from("<H", blob, 8) == (1,)
    assert struct.unpack_from("<I", blob, 10) == (len(blob),)
    guid = u.md.guid.encode()
    assert blob[14:16 + len(guid)] == struct.pack("<H", len(guid)) + guid
    model = u.md.modelName.encode()
    at = 16 + len(guid)
    assert blob[at:at + 2 + len(model)] == struct.pack("<H", len(model)) + model
    assert blob[state_code_offset(blob)] == STATE_CODES["StepComplete"]
    assert struct.unpack_from("<I", blob, len(blob) - 4) == (zlib.crc32(blob[:-4]),)
    # Deterministic: the same state serializes to the same bytes, and so does a second state
    # taken without a step between.
    assert fmu.serializeFMUState(state) == blob
    assert fmu.serializeFMUState(fmu.getFMUState()) == blob
    assert errors() == []


# --- in process -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", FMUS)
def test_set_state_replays_the_run_bit_for_bit(unzipped, name):
    u = unzipped[name]
    fmu = configured(u, name)
    run(u, fmu, 0, K1)
    state = fmu.getFMUState()
    reference = run(u, fmu, K1, K2)
    assert_meaningful(reference)
    replays = []
    for _ in range(2):  # a state can be set again and again
        fmu.setFMUState(state)
        assert fmu.getRealStatus(LAST_SUCCESSFUL_TIME) == pytest.approx(K1 * H, rel=1e-12)
        replays.append(run(u, fmu, K1, K2))
        assert_continues(name, replays[-1], reference)
    assert replays[0] == replays[1]
    assert errors() == []


@pytest.mark.parametrize("name", FMUS)
def test_a_second_instance_continues_from_the_state(unzipped, name):
    u = unzipped[name]
    first = configured(u, "first")
    run(u, first, 0, K1)
    state = first.getFMUState()
    blob = first.serializeFMUState(state)
    reference = run(u, first, K1, K2)
    assert_meaningful(reference)

    # By the serialized bytes, into an instance that was only instantiated ...
    by_bytes = instantiated(u, "by_bytes")
    copy = by_bytes.deserializeFMUState(blob)
    by_bytes.setFMUState(copy)
    assert by_bytes.serializeFMUState(copy) == blob
    # ... and by the first instance's handle, into one running with other parameters.
    by_handle = with_defaults(u, "by_handle")
    run(u, by_handle, 0, 10)
    by_handle.setFMUState(state)

    restored = run(u, by_bytes, K1, K2)
    assert_continues(name, restored, reference)
    assert run(u, by_handle, K1, K2) == restored
    assert errors() == []


# --- across processes -------------------------------------------------------------------------

WORKER = '''\
"""Runs FMUs in a process of its own for test_fmu_state.py: python worker.py JOB.json

The job (JSON) gives "fmus": role -> unzipped directory, GUID, model identifier, parameters
([setter, vr, value]), Real outputs and value references by name; "loop": "open" (inputs from
"schedule": per step a list of [vr, value]) or "closed" (tools/cosim.py's Gauss-Seidel master:
road -> plant, plant -> controller, the controller stepped first, its command -> plant);
"begin": "start" (set up and initialise with the parameters) or "restore" (instantiate only,
then deserialize and set each FMU's state from the file "restore"); the steps "first" to
"last"; optionally "save": serialize every FMU's state to that file at the end. Writes
"trace": per step, float.hex of every Real output of every FMU after the step.
"""
import json
import sys

from fmpy.fmi2 import FMU2Slave

H = 0.001
job = json.load(open(sys.argv[1]))
specs = job["fmus"]
fmus = {}
for role, spec in specs.items():
    fmus[role] = FMU2Slave(guid=spec["guid"], unzipDirectory=spec["directory"],
                           modelIdentifier=spec["model_identifier"], instanceName=role)
    fmus[role].instantiate()

if job["begin"] == "start":
    for role, fmu in fmus.items():
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        for setter, vr, value in specs[role]["parameters"]:
            getattr(fmu, setter)([vr], [value])
        fmu.exitInitializationMode()
else:
    blobs = json.load(open(job["restore"]))
    for role, fmu in fmus.items():
        fmu.setFMUState(fmu.deserializeFMUState(bytes.fromhex(blobs[role])))


def get(role, name):
    return fmus[role].getReal([specs[role]["vr"][name]])[0]


def put(role, name, value):
    fmus[role].setReal([specs[role]["vr"][name]], [value])


def open_loop(k):
    (fmu,) = fmus.values()
    for vr, value in job["schedule"][k]:
        fmu.setReal([vr], [value])
    fmu.doStep(k * H, H)


def closed_loop(k):
    put("plant", "road_height", get("road", "road_height"))
    put("controller", "reference", job["setpoint"])
    put("controller", "measured_displacement", get("plant", "body_displacement"))
    fmus["controller"].doStep(k * H, H)
    put("plant", "voltage", get("controller", "voltage"))
    fmus["plant"].doStep(k * H, H)
    fmus["road"].doStep(k * H, H)


step = {"open": open_loop, "closed": closed_loop}[job["loop"]]
trace = []
for k in range(job["first"], job["last"]):
    step(k)
    trace.append([x.hex() for role, fmu in fmus.items() for x in fmu.getReal(specs[role]["outputs"])])
json.dump(trace, open(job["trace"], "w"))
if "save" in job:
    states = {role: fmu.serializeFMUState(fmu.getFMUState()).hex() for role, fmu in fmus.items()}
    json.dump(states, open(job["save"], "w"))
for fmu in fmus.values():
    fmu.terminate()
    fmu.freeInstance()
'''


def fmu_spec(u, parameters):
    types = {v.name: v.type for v in u.md.modelVariables}
    return {
        "directory": str(u.directory),
        "guid": u.md.guid,
        "model_identifier": u.md.coSimulation.modelIdentifier,
        "parameters": [[SETTERS[types[n]], u.vr[n], value] for n, value in parameters.items()],
        "outputs": real_outputs(u),
        "vr": u.vr,
    }


def process_job(unzipped, case):
    """What the worker runs for `case`: one FMU with INPUTS, or the bump scenario's closed loop."""
    if case != "closed loop":
        u = unzipped[case]
        schedule = [[[u.vr[n], v] for n, v in INPUTS[case](k).items()] for k in range(K2)]
        return {"loop": "open", "fmus": {case: fmu_spec(u, PARAMETERS[case])}, "schedule": schedule}
    bump = SCENARIOS["bump"]
    assert bump.voltage_limit is None and SAMPLE_TIME == H
    fmus = {
        "road": fmu_spec(unzipped["RoadProfile"], {"profile": bump.road_profile}),
        "controller": fmu_spec(unzipped[CONTROLLERS["ADRC"]], {"sample_time": SAMPLE_TIME}),
        "plant": fmu_spec(unzipped["VcmQuarterCar"], {}),
    }
    return {"loop": "closed", "fmus": fmus, "setpoint": bump.setpoint}


@pytest.fixture
def spawn(tmp_path):
    """Runs the worker on a job in a new Python process and returns its trace."""
    script = tmp_path / "worker.py"
    script.write_text(WORKER)

    def run_process(label, **job):
        job["trace"] = str(tmp_path / f"{label}.trace.json")
        job_file = tmp_path / f"{label}.job.json"
        job_file.write_text(json.dumps(job))
        done = subprocess.run([sys.executable, str(script), str(job_file)], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, f"process {label} failed:\n{done.stdout}\n{done.stderr}"
        return [tuple(row) for row in json.loads(Path(job["trace"]).read_text())]

    return run_process


@pytest.mark.parametrize("case", [*FMUS, "closed loop"])
def test_a_state_saved_in_one_process_continues_in_another(unzipped, spawn, tmp_path, case):
    job = process_job(unzipped, case)
    state_file = str(tmp_path / "state.json")
    whole = spawn("uninterrupted", **job, begin="start", first=0, last=K2)
    head = spawn("A", **job, begin="start", first=0, last=K1, save=state_file)
    tail = spawn("B", **job, begin="restore", restore=state_file, first=K1, last=K2)
    assert_meaningful(whole[K1:])
    assert head == whole[:K1]
    assert_continues(case, tail, whole[K1:])


# --- bad blobs --------------------------------------------------------------------------------

DAMAGES = [
    pytest.param(lambda good, other: b"", "is empty", id="empty"),
    pytest.param(lambda good, other: good[:10], "too short", id="ten bytes"),
    pytest.param(lambda good, other: good[:-1], "header says", id="last byte dropped"),
    pytest.param(lambda good, other: good[: len(good) // 2], "header says", id="half"),
    pytest.param(lambda good, other: good + b"\0", "header says", id="a byte appended"),
    pytest.param(lambda good, other: flipped(good, 2), "magic", id="byte in the magic"),
    pytest.param(lambda good, other: flipped(good, 11), "header says", id="byte in the length"),
    pytest.param(lambda good, other: flipped(good, 20), "corrupt", id="byte in the GUID"),
    pytest.param(lambda good, other: flipped(good, len(good) // 2), "corrupt", id="byte in the middle"),
    pytest.param(lambda good, other: flipped(good, len(good) - 5), "corrupt", id="last byte before the checksum"),
    pytest.param(lambda good, other: flipped(good, len(good) - 2), "corrupt", id="byte in the checksum"),
    pytest.param(lambda good, other: patched(good, 8, "<H", 2), "version 2", id="format version 2"),
    pytest.param(lambda good, other: other, "another FMU", id="another FMU"),
    pytest.param(lambda good, other: sealed(good[:-5]), "ends early", id="cut short, checksum fixed"),
    pytest.param(lambda good, other: with_state_code(good, 9), "state code 9", id="state code 9, checksum fixed"),
]


@pytest.mark.parametrize("damage,text", DAMAGES)
@pytest.mark.parametrize("name", FMUS)
def test_a_bad_blob_is_refused_and_changes_nothing(unzipped, name, damage, text):
    u = unzipped[name]
    victim, twin = configured(u, "victim"), configured(u, "twin")
    assert run(u, victim, 0, 20) == run(u, twin, 0, 20)
    good = victim.serializeFMUState(victim.getFMUState())
    other = blob_at(unzipped[OTHER[name]], "other", 5)
    bad = damage(good, other)
    assert bad != good

    expect_error(victim.deserializeFMUState, bad, text=text, instance="victim")
    assert all("fmi2DeSerializeFMUstate" in m.text for m in errors("victim")), errors("victim")
    if text == "another FMU":
        assert OTHER[name] in errors("victim")[-1].text

    after = run(u, victim, 20, 30)
    assert after == run(u, twin, 20, 30)
    # The state functions still work for a good blob.
    restore(victim, good)
    assert_continues(name, run(u, victim, 20, 30), after)
    assert errors("twin") == []


# --- modes ------------------------------------------------------------------------------------


def restored_from(u, state, source, target):
    """A state taken in `state` from `source(u, "source")` (checked to carry its code), restored
    into `target(u, "target")` after ten steps of it: the next step is refused as an illegal
    call in that state. Returns the target and its ten steps' outputs."""
    blob = blob_in_state(source(u, "source"), state)
    fmu = target(u, "target")
    before = run(u, fmu, 0, 10)
    restore(fmu, blob)
    expect_error(fmu.doStep, 10 * H, H, text=f"Illegal call sequence (state {state})", instance="target")
    return fmu, before


@pytest.mark.parametrize("name", FMUS)
def test_a_state_from_instantiated_restores_instantiated(unzipped, name):
    u = unzipped[name]
    target, before = restored_from(u, "Instantiated", instantiated, configured)
    target.setupExperiment(startTime=0.0)
    target.enterInitializationMode()
    target.exitInitializationMode()
    restarted = run(u, target, 0, 50)
    # The start values came back with the state: the run is a fresh default instance's.
    assert restarted == run(u, with_defaults(u, "fresh"), 0, 50)
    assert restarted[:10] != before


@pytest.mark.parametrize("name", FMUS)
def test_a_state_from_initialization_mode_restores_initialization_mode(unzipped, name):
    u = unzipped[name]
    target, _ = restored_from(u, "InitializationMode", initialising, with_defaults)
    expect_error(target.setupExperiment, None, 0.0, None, text="Illegal call sequence", instance="target")
    target.exitInitializationMode()
    # The parameters set in Initialization Mode came back with the state.
    assert run(u, target, 0, 50) == run(u, configured(u, "twin"), 0, 50)


@pytest.mark.parametrize("name", FMUS)
def test_a_state_after_terminate_restores_terminated(unzipped, name):
    u = unzipped[name]
    source = configured(u, "source")
    run(u, source, 0, 50)
    final = outputs_now(u, source)
    source.terminate()
    blob = blob_in_state(source, "Terminated")

    target = instantiated(u, "target")
    restore(target, blob)
    expect_error(target.doStep, 50 * H, H, text="Illegal call sequence (state Terminated)", instance="target")
    assert_continues(name, [outputs_now(u, target)], [final])
    assert target.reset() == fmi2OK  # Terminated -> Instantiated, as for any terminated instance


# --- freed states -----------------------------------------------------------------------------

NOT_LIVE = "not a live FMU state"


def assert_refused(fmu, instance, raw_handle):
    """Every call that takes a handle refuses a dead one with a message."""
    for call in (fmu.setFMUState, fmu.serializeFMUState, fmu.freeFMUState):
        expect_error(call, fmi2FMUstate(raw_handle), text=NOT_LIVE, instance=instance)


@pytest.mark.parametrize("name", FMUS)
def test_a_freed_state_is_refused(unzipped, name):
    u = unzipped[name]
    fmu, twin = configured(u, "owner"), configured(u, "twin")
    run(u, fmu, 0, 10)
    run(u, twin, 0, 10)
    state = fmu.getFMUState()
    copy = fmu.deserializeFMUState(fmu.serializeFMUState(state))
    handles = (state.value, copy.value)
    assert all(handles) and handles[0] != handles[1]
    for s in (state, copy):
        fmu.freeFMUState(s)
        assert s.value is None  # fmi2FreeFMUstate sets *FMUstate to NULL
    fmu.freeFMUState(fmi2FMUstate())  # freeing NULL does nothing (FMI 2.0)
    for raw in handles:
        assert_refused(fmu, "owner", raw)
    assert run(u, fmu, 10, 30) == run(u, twin, 10, 30)


@pytest.mark.parametrize("name", FMUS)
def test_states_are_freed_with_their_instance(unzipped, name):
    u = unzipped[name]
    owner, other = configured(u, "owner"), configured(u, "other")
    run(u, owner, 0, 10)
    raw = owner.getFMUState().value
    expected = run(u, owner, 10, 20)
    other.setFMUState(fmi2FMUstate(raw))  # alive while its instance is
    free(owner)
    assert_refused(other, "other", raw)
    # What `other` took from the state is its own.
    assert_continues(name, run(u, other, 10, 20), expected)


# --- fmpy's own resume: simulate_fmu(fmu_state=...) -------------------------------------------

RESUME = r'''
import sys
import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy import extract

fmu, mode, state_file, out = sys.argv[1:5]
signal = np.array([(0.0, 0.0), (0.1, 0.0), (0.1, 4.0), (1.0, 4.0)], dtype=[("time", "f8"), ("voltage", "f8")])
common = dict(input=signal, output_interval=0.001, output=["body_displacement", "coil_current"])
if mode == "whole":
    result = simulate_fmu(fmu, stop_time=0.5, **common)
elif mode == "save":
    md = read_model_description(fmu)
    instance = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier=md.coSimulation.modelIdentifier)
    instance.instantiate()
    result = simulate_fmu(fmu, stop_time=0.25, fmu_instance=instance, model_description=md, terminate=False, **common)
    state = instance.getFMUState()
    open(state_file, "wb").write(instance.serializeFMUState(state))
    instance.freeFMUState(state)
    instance.terminate()
    instance.freeInstance()
else:  # a fresh process resumes from the file, fmpy's way: no initialization
    result = simulate_fmu(fmu, start_time=0.25, stop_time=0.5, fmu_state=open(state_file, "rb").read(), **common)
np.save(out, result)
'''


def test_fmpy_simulate_fmu_resumes_a_saved_run_in_a_fresh_process(fmu_dir, tmp_path):
    """fmpy's save-and-resume workflow (fmpy issues #25, #304, #811): simulate_fmu to t1 keeping
    the instance, serialize its state to a file; a fresh process passes the bytes as
    `fmu_state` to simulate_fmu from t1 to t2. The resumed run equals the uninterrupted one."""
    script = tmp_path / "resume.py"
    script.write_text(RESUME)
    fmu = str(Path(fmu_dir) / "VcmQuarterCar.fmu")
    state = tmp_path / "plant.state"

    def run(mode):
        out = tmp_path / f"{mode}.npy"
        done = subprocess.run([sys.executable, str(script), fmu, mode, str(state), str(out)],
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        return __import__("numpy").load(out)

    whole, saved, resumed = run("whole"), run("save"), run("resume")
    assert saved["time"][-1] == pytest.approx(0.25) and resumed["time"][0] == pytest.approx(0.25)
    tail = whole[whole["time"] >= 0.25 - 1e-9]
    assert len(tail) == len(resumed)
    assert abs(tail["body_displacement"]).max() > 1e-4, "the run must be doing something"
    # fmpy computes communication points as start + n*interval, so the resumed run's steps
    # (0.25 + n*0.001) differ from the whole run's ((250 + n)*0.001) in the last bits: the plant
    # then discretises a step a few ulps different. Equal to rounding, not bit for bit, and only
    # because the master's steps differ (the bit-for-bit tests above use identical steps).
    steps_differ = (abs(__import__("numpy").diff(tail["time"]) - __import__("numpy").diff(resumed["time"])) > 0).any()
    for name in ("body_displacement", "coil_current"):
        scale = abs(tail[name]).max()
        assert abs(tail[name] - resumed[name]).max() <= 1e-12 * scale, name
        if not steps_differ:
            assert [x.hex() for x in tail[name].tolist()] == [x.hex() for x in resumed[name].tolist()], name
