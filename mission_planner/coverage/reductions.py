"""Graph reductions of the thesis (section 4.2), chosen by name: ``reduce(problem, "alternating")``.

Each reduction removes edges (sets them to inf) from the coverage GTSP built by
``coverage.graph.build_problem`` (vertex 0 the start, 1 + 2i pass i up, 2 + 2i pass i down),
so the solver has fewer choices and finishes sooner, at the price of possibly longer tours.
Edges of the start vertex are always kept: removing them could only make the tour impossible.

- ``complete``: nothing removed.
- ``specified``: directions fixed in sweep order, the 1st, 3rd, ... pass (cell by cell, left
  to right) driven down and the 2nd, 4th, ... up, as a lawnmower would.
- ``alternating``: no edge between two vertices of the same direction (up -> up, down -> down).
- ``restricted:Z``: no pass-to-pass edge heavier than mean + Z * std of the remaining weights.
- combinations joined by ``+``, applied left to right: ``specified+restricted:1.5``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mission_planner.coverage.solvers.problem import GtspProblem
from mission_planner.errors import InfeasiblePlan, InvalidOption

__all__ = ["REDUCTIONS", "check_reduced", "parse_graph", "reduce"]

Reduction = Callable[[np.ndarray, float | None], None]  # edits pass-to-pass weights in place


def _specified(w: np.ndarray, _z: float | None) -> None:
    n = w.shape[0] // 2
    banned = np.where(np.arange(n) % 2 == 0, 0, 1) + 2 * np.arange(n)  # pass 0: ban up (0)
    w[banned, :] = np.inf
    w[:, banned] = np.inf


def _alternating(w: np.ndarray, _z: float | None) -> None:
    up = np.arange(w.shape[0]) % 2 == 0
    same = up[:, None] == up[None, :]
    w[same] = np.inf


def _restricted(w: np.ndarray, z: float | None) -> None:
    assert z is not None
    finite = w[np.isfinite(w)]
    if finite.size == 0:
        return
    w[w > finite.mean() + z * finite.std()] = np.inf


REDUCTIONS: dict[str, tuple[Reduction, bool]] = {  # name -> (function, takes Z)
    "complete": (lambda w, z: None, False),
    "specified": (_specified, False),
    "alternating": (_alternating, False),
    "restricted": (_restricted, True),
}


def parse_graph(spec: str) -> list[tuple[str, float | None]]:
    """'specified+restricted:1.5' -> [('specified', None), ('restricted', 1.5)]."""
    steps: list[tuple[str, float | None]] = []
    for part in spec.split("+"):
        name, _, arg = part.strip().partition(":")
        if name not in REDUCTIONS:
            raise InvalidOption(
                f"unknown --graph {name!r}; choose from {', '.join(sorted(REDUCTIONS))} "
                "(restricted takes :Z, combine with +)"
            )
        takes_z = REDUCTIONS[name][1]
        if takes_z:
            try:
                z = float(arg)
            except ValueError:
                raise InvalidOption(
                    f"--graph {name} needs a number: {name}:Z, e.g. {name}:1.5"
                ) from None
            steps.append((name, z))
        elif arg:
            raise InvalidOption(f"--graph {name} takes no argument, got {name}:{arg}")
        else:
            steps.append((name, None))
    return steps


def reduce(problem: GtspProblem, spec: str) -> GtspProblem:
    """The coverage GTSP with the edges of reduction ``spec`` removed (a new problem)."""
    steps = parse_graph(spec)
    weights = problem.weights.copy()
    between_passes = weights[1:, 1:]  # a view: reductions edit it in place
    for name, z in steps:
        REDUCTIONS[name][0](between_passes, z)
    reduced = GtspProblem(weights=weights, clusters=problem.clusters)
    check_reduced(reduced, spec)
    return reduced


def check_reduced(problem: GtspProblem, spec: str) -> None:
    """Fail early, naming the reduction, when some pass can no longer be reached from another.

    With two passes or more, every pass of a tour has a pass before or after it, so a pass with
    no finite pass-to-pass edge at all (in or out) makes every tour impossible.
    """
    if problem.n_clusters <= 2:
        return
    finite = np.isfinite(problem.weights[1:, 1:])
    np.fill_diagonal(finite, False)
    usable = finite.any(axis=0) | finite.any(axis=1)
    for k, members in enumerate(problem.clusters[1:]):
        if not usable[np.asarray(members) - 1].any():
            hint = " (try a larger Z)" if "restricted" in spec else ""
            raise InfeasiblePlan(
                f"--graph {spec} leaves pass {k} with no edge to or from another pass, "
                f"so no tour exists{hint}"
            )
