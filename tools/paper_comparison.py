"""The main job's co-simulation half: ADRC and PID, each with the plant and the road, through
fmpy on the paper's step and bump scenarios (and the bench cam), printed and written as the
paper-comparison table.

    python tools/paper_comparison.py --fmu-dir target/fmu --out results/
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

from cosim import BENCH, BENCH_SENSOR, PLANT_OUTPUTS, SCENARIOS, metrics, run_closed_loop
from figures_of_merit import TITLES, table_columns

COLUMNS = table_columns(*TITLES)


def fmt(value, scale):
    return "-" if value is None else f"{value * scale:.3f}"


def ratio(a, b):
    return "-" if a is None or b in (None, 0.0) else f"{a / b:.3f}"


def write_trace(path: Path, trace) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "setpoint", "road_height", "voltage", *PLANT_OUTPUTS])
        for k, t in enumerate(trace.time):
            w.writerow([repr(float(t)), trace.setpoint, repr(float(trace.road_height[k])), repr(float(trace.voltage[k])),
                        *(repr(float(trace.plant[n][k])) for n in PLANT_OUTPUTS)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu-dir", type=Path, default=Path("target/fmu"))
    parser.add_argument("--out", type=Path, default=Path("results"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    results = {}
    for scenario in [*SCENARIOS.values(), BENCH_SENSOR, BENCH]:
        for master in ("gauss-seidel", "jacobi"):
            for controller in ("ADRC", "PID"):
                trace = run_closed_loop(args.fmu_dir, controller, scenario, master)
                write_trace(args.out / f"{scenario.name}_{controller.lower()}_{master}.csv", trace)
                results[scenario.name, master, controller] = metrics(trace)

    lines = [
        "# The paper's comparison, co-simulated with fmpy",
        "",
        "RoadProfile + controller FMU + VcmQuarterCar, communication step = sample time = 1 ms.",
        "Gauss-Seidel: controller stepped before the plant (the paper's zero-delay loop, identical to",
        "the native simulator). Jacobi: all FMUs stepped in parallel (one sample of delay).",
        "cam_bench_sensor: the cam at 24 V with the controllers reading the plant's measured_displacement",
        "through the bench's 20 um laser (+-50 mm) and 16-bit DAQ; the paper's bench: PID about 2 mm, ADRC below 1 mm.",
        "cam_bench: that on the plant with Table 1's limits (10.6 A, 87 N, the 56.3 mm stroke's end-stops).",
        "",
        "| scenario | master | controller | " + " | ".join(c[1] for c in COLUMNS) + " |",
        "|---|---|---|" + "---|" * len(COLUMNS),
    ]
    for (scenario, master, controller), m in results.items():
        cells = " | ".join(fmt(m[key], scale) for key, _, scale in COLUMNS)
        lines.append(f"| {scenario} | {master} | {controller} | {cells} |")

    gs = {(s, c): results[s, "gauss-seidel", c] for s in [*SCENARIOS, BENCH_SENSOR.name, BENCH.name]
          for c in ("ADRC", "PID")}
    step_a, step_p, bump_a, bump_p = gs["step", "ADRC"], gs["step", "PID"], gs["bump", "ADRC"], gs["bump", "PID"]
    lines += [
        "",
        "| claim (Gauss-Seidel) | paper | co-simulation |",
        "|---|---|---|",
        f"| step overshoot ADRC/PID | 0.2 | {ratio(step_a['overshoot'], step_p['overshoot'])} |",
        f"| step settling (2 %) ADRC/PID | 0.5 | {ratio(step_a['settling_time_2'], step_p['settling_time_2'])} |",
        f"| rise to 50 %, ADRC vs PID [s] | ADRC slower | {fmt(step_a['rise_time_50'], 1)} vs {fmt(step_p['rise_time_50'], 1)} |",
        f"| bump body peak ADRC/PID | 0.17 | {ratio(bump_a['peak_body_displacement'], bump_p['peak_body_displacement'])} |",
        f"| bump suspension deflection ADRC/PID | 1.1715 | {ratio(bump_a['peak_suspension_deflection'], bump_p['peak_suspension_deflection'])} |",
        f"| bench (cam, 50 rpm) body peak, PID / ADRC [mm] | about 2 / below 1 | "
        f"{fmt(gs[BENCH.name, 'PID']['peak_body_displacement'], 1e3)} / "
        f"{fmt(gs[BENCH.name, 'ADRC']['peak_body_displacement'], 1e3)} (with the bench's sensor, 24 V and Table 1's limits) |",
    ]
    table = "\n".join(lines) + "\n"
    (args.out / "paper_comparison.md").write_text(table)
    print(table)
    print(f"wrote {args.out / 'paper_comparison.md'} and the traces beside it")


if __name__ == "__main__":
    main()
