"""Shared fixtures: where the project's and the shared lakes are, skipping when absent."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
GEODATA = ROOT / "geodata"
SHARED = ROOT.parent / "shared"
SHARED_GEODATA = SHARED / "geodata"
SITL_RECORDS = SHARED / "sitl_records"

SHARED_LAKES = (
    sorted(p.stem for p in SHARED_GEODATA.glob("*.geojson")) if SHARED_GEODATA.is_dir() else []
)


def shared_lake(name: str) -> Path:
    """Path of a lake in ../shared/geodata, or skip the test saying why."""
    path = SHARED_GEODATA / f"{name}.geojson"
    if not path.is_file():
        pytest.skip(
            f"../shared/geodata/{name}.geojson is not present (needs the shared data folder)"
        )
    return path


@pytest.fixture
def sample_lake() -> Path:
    return GEODATA / "sample_lake.geojson"


def sitl_record(name: str) -> Path:
    """A file recorded on real ArduPilot SITL (../shared/sitl_records), or skip saying why."""
    path = SITL_RECORDS / name
    if not path.is_file():
        pytest.skip(f"../shared/sitl_records/{name} is not present (needs the shared data folder)")
    return path


@pytest.fixture(scope="session", autouse=True)
def _compiled_solver() -> None:
    """Compile the native solver's kernels once per test process, before any test: a solve's
    time limit counts compiling (about 30 s on a fresh machine), and tests bound their solves by
    iterations, so that the first test to solve is not cut short by a compile the others do not
    pay. With ``-n 2`` both processes compile at once (numba writes its cache atomically)."""
    from mission_planner.coverage.solvers.native import warm_up

    warm_up()


@functools.cache
def sample_boat_plan() -> Any:
    """The sample lake planned for a boat at 60 m swath, 25 m turns (300 iterations), once
    per test session: the campaign, geofence and simulator tests all start from it."""
    from mission_planner.planner import plan

    return plan(
        GEODATA / "sample_lake.geojson",
        swath_width=60,
        turn_radius=25,
        iterations=300,
        vehicle="boat",
    )
