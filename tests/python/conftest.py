"""Shared fixtures: where the packaged FMUs and the project live.

`cargo xtask test` packages the FMUs first and passes FMU_DIR and PROJECT_ROOT; run alone,
pytest falls back to target/fmu under the repository.
"""
import os
import sys
from pathlib import Path

import pytest

PROJECT_ROOT = Path(os.environ.get("PROJECT_ROOT", Path(__file__).resolve().parents[2]))
FMU_DIR = Path(os.environ.get("FMU_DIR", PROJECT_ROOT / "target" / "fmu"))
FMU_NAMES = ("AdrcController", "PidController", "VcmQuarterCar", "RoadProfile")

# tools/ holds the co-simulation helpers shared by the main job and the tests.
sys.path.insert(0, str(PROJECT_ROOT / "tools"))


@pytest.fixture(scope="session")
def project_root() -> Path:
    return PROJECT_ROOT


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    missing = [n for n in FMU_NAMES if not (FMU_DIR / f"{n}.fmu").is_file()]
    if missing:
        pytest.fail(f"FMUs {missing} not found in {FMU_DIR}: run `cargo xtask package` first")
    return FMU_DIR
