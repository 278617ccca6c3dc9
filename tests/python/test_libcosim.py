"""A second, independent co-simulation engine (OSP libcosim through libcosimpy) runs our FMUs.

libcosim's fixed-step algorithm steps every FMU in parallel and then copies the connections,
so it is a Jacobi master: it must give exactly the trace of `cosim.run_closed_loop(...,
master="jacobi")`, which has the plant see the command of the previous sample.
"""
import numpy as np
import pytest
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from cosim import CONTROLLERS, SAMPLE_TIME, SCENARIOS, run_closed_loop

STEP_NS = round(SAMPLE_TIME * 1e9)


def libcosim_body_displacement(fmu_dir, controller, scenario):
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=STEP_NS)
    road = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_dir / "RoadProfile.fmu"), instance_name="road"))
    ctrl = ex.add_local_slave(
        CosimLocalSlave(fmu_path=str(fmu_dir / f"{CONTROLLERS[controller]}.fmu"), instance_name="controller")
    )
    plant = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_dir / "VcmQuarterCar.fmu"), instance_name="plant"))
    vr = {i: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for i in (road, ctrl, plant)}
    connections = [
        (road, "road_height", plant, "road_height"),
        (plant, "body_displacement", ctrl, "measured_displacement"),
        (ctrl, "voltage", plant, "voltage"),
    ]
    for source, output, target, inp in connections:
        assert ex.connect_real_variables(source, vr[source][output], target, vr[target][inp]) == 0
    ex.integer_initial_value(road, vr[road]["profile"], scenario.road_profile)
    ex.real_initial_value(ctrl, vr[ctrl]["reference"], scenario.setpoint)
    series = CosimObserver.create_time_series()
    ex.add_observer(series)
    series.start_time_series(plant, value_reference=vr[plant]["body_displacement"], variable_type=CosimVariableType.REAL)
    samples = round(scenario.duration / SAMPLE_TIME)
    ex.simulate_until(target_time=samples * STEP_NS)
    times, _, values = series.time_series_real_samples(
        plant, vr[plant]["body_displacement"], from_step=0, sample_count=samples + 1
    )
    return np.array(times) * 1e-9, np.array(values)


@pytest.mark.parametrize("scenario", ["step", "bump"])
@pytest.mark.parametrize("controller", ["ADRC", "PID"])
def test_libcosim_reproduces_the_jacobi_master(fmu_dir, controller, scenario):
    times, x = libcosim_body_displacement(fmu_dir, controller, SCENARIOS[scenario])
    jacobi = run_closed_loop(fmu_dir, controller, SCENARIOS[scenario], master="jacobi")
    k = np.rint(times / SAMPLE_TIME).astype(int)
    assert len(k) > 0.9 * len(jacobi.time), f"libcosim recorded only {len(k)} samples"
    worst = np.max(np.abs(x - jacobi.plant["body_displacement"][k]))
    assert worst <= 1e-12, f"{worst:e} m"
    # ... and it really is the delayed loop, not the zero-delay one.
    gauss_seidel = run_closed_loop(fmu_dir, controller, SCENARIOS[scenario])
    assert np.max(np.abs(x - gauss_seidel.plant["body_displacement"][k])) > 1e-6
