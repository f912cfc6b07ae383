"""Shared fixtures for the blind-coverage tests: small environments solved once per session."""

from __future__ import annotations

import pytest
from shapely.geometry import Polygon, box

from mission_planner.blind import plan_blind
from mission_planner.blind.environments import environment


@pytest.fixture(scope="session")
def brick():
    return environment("brick")


@pytest.fixture(scope="session")
def brick_result(brick):
    """The brick at θ = 1°, both planners (about two seconds)."""
    return plan_blind(brick.polygon, brick.start_xy_m, radius_m=0.3, theta_deg=1.0)


@pytest.fixture(scope="session")
def pillar_room() -> Polygon:
    """A 6 m x 4 m room with a square pillar in the middle."""
    return box(0, 0, 6, 4).difference(box(2.5, 1.5, 3.5, 2.5))


@pytest.fixture(scope="session")
def open_room_3deg():
    """The open room at θ = 3°, where the Theorem 3 bound leaves the middle uncoverable."""
    env = environment("open_room")
    return plan_blind(env.polygon, env.start_xy_m, radius_m=0.3, theta_deg=3.0)
