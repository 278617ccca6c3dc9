"""How the tables show the closed loop's figures of merit (`cosim.metrics`, `vcm_adrc::metrics`):
each figure's column title and the scale from SI to the unit in that title. Shared by the
paper-comparison table (`paper_comparison.py`) and the sweep's summary (`sweep.py`).
"""
from __future__ import annotations

# figure: (column title, scale), in the order of `vcm_adrc::metrics::Metrics`
TITLES = {
    "overshoot": ("overshoot [mm]", 1e3),
    "rise_time_50": ("rise 50 % [s]", 1.0),
    "settling_time_5": ("settling 5 % [s]", 1.0),
    "settling_time_2": ("settling 2 % [s]", 1.0),
    "peak_body_displacement": ("peak body [mm]", 1e3),
    "peak_suspension_deflection": ("peak susp. defl. [mm]", 1e3),
    "peak_tire_deflection": ("peak tyre defl. [mm]", 1e3),
    "rms_body_acceleration": ("RMS body acc. [m/s2]", 1.0),
    "peak_voltage": ("peak voltage [V]", 1.0),
    "peak_current": ("peak current [A]", 1.0),
}


def table_columns(*figures: str) -> tuple[tuple[str, str, float], ...]:
    """(figure, column title, scale) for each of `figures`, in the order given."""
    return tuple((figure, *TITLES[figure]) for figure in figures)
