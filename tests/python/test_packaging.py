"""`cargo xtask package` never leaves a broken FMU: killed at random moments while it writes the
archives, every `.fmu` and `.ssp` in its output folder is the previous complete file or the new
complete one (each archive goes to a temporary beside it and is renamed into place), and the
next complete run removes the temporaries the killed ones left.

It packages into a folder of its own (`--out`), from the binaries the test run already built,
so `target/fmu` is not touched while other tests read it.
"""
import os
import random
import signal
import stat
import subprocess
import time
import zipfile
from pathlib import Path

KILLS = 4


def package_command(out: Path) -> list[str]:
    return ["cargo", "xtask", "package", "--host-only", "--out", str(out)]


def snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    """Every file under `folder` (the FMI 2.0 archives and the FMI 3.0 ones in `fmi3/`), read
    while the packaging runs: a temporary it renames between the listing and the stat is gone."""
    files = {}
    for p in folder.rglob("*") if folder.is_dir() else ():
        try:
            status = p.stat()
        except FileNotFoundError:
            continue
        if stat.S_ISREG(status.st_mode):
            files[str(p.relative_to(folder))] = (status.st_size, status.st_mtime_ns)
    return files


def run_and_watch(project_root: Path, out: Path, kill_after: float | None) -> tuple[float, float]:
    """Runs the packaging; returns (seconds until the folder first changed, seconds in all).
    With `kill_after`, SIGKILLs its whole process group that long after the first change."""
    before = snapshot(out)
    started = time.monotonic()
    process = subprocess.Popen(package_command(out), cwd=project_root, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, start_new_session=True)
    changed = None
    while process.poll() is None:
        now = time.monotonic()
        if changed is None and snapshot(out) != before:
            changed = now
        if changed is not None and kill_after is not None and now - changed >= kill_after:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            break
        time.sleep(0.001)
    end = time.monotonic()
    if kill_after is None:
        assert process.returncode == 0, "cargo xtask package failed"
    return (changed or end) - started, end - started


def archives(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.suffix in (".fmu", ".ssp")}


def temporaries(folder: Path) -> list[str]:
    return [p.name for p in folder.rglob("*") if ".partial-" in p.name]


def test_a_killed_package_leaves_every_archive_complete(project_root, tmp_path):
    out = tmp_path / "fmu"
    first_change, total = run_and_watch(project_root, out, kill_after=None)
    reference = archives(out)
    names = ["AdrcController.fmu", "PidController.fmu", "RoadProfile.fmu", "VcmQuarterCar.fmu"]
    loops = ["ClosedLoop.ssp", "ClosedLoopPid.ssp"]
    scheduled = ["fmi3/scheduled/AdrcController.fmu", "fmi3/scheduled/PidController.fmu"]
    assert sorted(reference) == sorted([*names, *loops, *(f"fmi3/{n}" for n in names + loops), *scheduled])
    for name, data in reference.items():
        with zipfile.ZipFile(out / name) as z:
            assert z.testzip() is None, name
    writing = total - first_change  # the phase in which the archives are written
    assert writing > 0
    rng = random.Random(16)
    hit = 0
    for _ in range(KILLS):
        run_and_watch(project_root, out, kill_after=rng.uniform(0, writing))
        found = archives(out)
        # Every archive is whole and equal to a complete one (the builds are deterministic, so
        # the previous and the new complete file are the same bytes).
        assert sorted(found) == sorted(reference)
        for name, data in found.items():
            assert data == reference[name], f"{name} is not a complete archive after a kill"
        partial = temporaries(out)
        hit += bool(partial)
        assert all(p.startswith(".") for p in partial), partial
    # A complete run clears what the killed ones left.
    run_and_watch(project_root, out, kill_after=None)
    assert temporaries(out) == []
    assert sorted(snapshot(out)) == sorted(reference)
    assert archives(out) == reference
    print(f"{KILLS} kills in a {writing:.1f} s write phase, {hit} left a temporary behind")
