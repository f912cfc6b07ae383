"""Checks and small helpers shared by the two clustering methods."""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence
from typing import TypeVar

from mission_planner.coverage.multi.executor import Executor
from mission_planner.coverage.types import Pass
from mission_planner.errors import InvalidOption

__all__ = ["MIN_SOLVE_S", "check_inputs", "map_largest_first", "time_share"]

#: No per-vehicle solve gets less than this, however few passes it has (seconds).
MIN_SOLVE_S = 0.2

T = TypeVar("T")
R = TypeVar("R")


def check_inputs(passes: list[Pass], vehicles: int, time_limit_s: float) -> None:
    """Refuse what no plan can come from, saying what to change."""
    if not passes:
        raise InvalidOption("no passes to share between vehicles (is the area empty?)")
    try:
        whole = operator.index(vehicles)
    except TypeError:
        whole = 0
    if isinstance(vehicles, bool) or whole < 1:
        raise InvalidOption(f"--vehicles must be a whole number >= 1, got {vehicles!r}")
    if not (math.isfinite(time_limit_s) and time_limit_s > 0):
        raise InvalidOption(f"--time-limit must be > 0 s, got {time_limit_s}")


def time_share(time_limit_s: float, part: int, whole: int) -> float:
    """A sub-problem's solver time: its share of passes of the budget, at least MIN_SOLVE_S."""
    return max(MIN_SOLVE_S, time_limit_s * part / max(whole, 1))


def map_largest_first(
    executor: Executor, fn: Callable[[T], R], items: Sequence[T], size: Callable[[T], int]
) -> list[R]:
    """``executor.map`` with the biggest items submitted first (a pool then ends together),
    results back in the items' order."""
    order = sorted(range(len(items)), key=lambda i: -size(items[i]))
    done = executor.map(fn, [items[i] for i in order])
    out: dict[int, R] = dict(zip(order, done, strict=True))
    return [out[i] for i in range(len(items))]
