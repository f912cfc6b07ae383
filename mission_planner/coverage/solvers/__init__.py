"""GTSP solvers chosen by name: ``solve(problem, method="ortools", ...)``.

Every solver is a plain function ``(problem, *, time_limit_s, seed, progress) -> GtspSolution``
in a module of its own, registered by name in ``SOLVERS`` (name -> module); the CLI's
``--solver`` choices are its keys. A solver's module (numba, OR-Tools) is imported only when
that solver runs, so naming them costs nothing. Those in ``WARM_STARTS`` also take
``initial``, a tour to start from.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module

import numpy as np

from mission_planner.coverage.solvers.problem import (
    GtspProblem,
    GtspSolution,
    ProgressCallback,
    tour_cost,
)
from mission_planner.errors import InvalidOption

__all__ = [
    "SOLVERS",
    "WARM_STARTS",
    "GtspProblem",
    "GtspSolution",
    "ProgressCallback",
    "solve",
    "tour_cost",
]

Solver = Callable[..., GtspSolution]

SOLVERS: dict[str, str] = {
    "ortools": "mission_planner.coverage.solvers.ortools",
    "native": "mission_planner.coverage.solvers.native",
    "exact": "mission_planner.coverage.solvers.exact",
}
#: Solvers that start from a given tour when asked (the others start from their own).
WARM_STARTS = frozenset({"native"})
#: How each solver takes an iteration bound (exact has none: a proof or its time limit).
_ITERATION_ARG = {
    "native": "max_iterations",
    "ortools": "solution_limit",
    "exact": "max_iterations",
}


def solve(
    problem: GtspProblem,
    method: str = "ortools",
    *,
    time_limit_s: float = 10.0,
    seed: int = 0,
    progress: ProgressCallback | None = None,
    initial: np.ndarray | None = None,
    iterations: int | None = None,
) -> GtspSolution:
    """Solve ``problem`` with the solver registered under ``method``.

    ``initial`` (vertex ids in visiting order, e.g. an earlier solution's ``tour``) is where a
    solver in ``WARM_STARTS`` starts its search; the others ignore it. ``iterations`` bounds
    the search by work instead of time, so a seed gives the same tour on any machine: the
    native solver's perturbations, OR-Tools' solution limit, the exact solver's native warm
    start (CP-SAT itself stops at a proof or its time limit). The time limit still caps it.
    """
    try:
        module = SOLVERS[method]
    except KeyError:
        raise InvalidOption(
            f"unknown solver {method!r}; choose one of {', '.join(sorted(SOLVERS))}"
        ) from None
    if time_limit_s <= 0:
        raise InvalidOption(f"time limit must be > 0 s, got {time_limit_s}")
    if iterations is not None and iterations < 0:
        raise InvalidOption(f"--iterations must be >= 0, got {iterations}")
    extra: dict[str, object] = {}
    if initial is not None and method in WARM_STARTS:
        extra["initial"] = initial
    if iterations is not None and method in _ITERATION_ARG:
        extra[_ITERATION_ARG[method]] = iterations
    solver: Solver = import_module(module).solve
    return solver(problem, time_limit_s=time_limit_s, seed=seed, progress=progress, **extra)
