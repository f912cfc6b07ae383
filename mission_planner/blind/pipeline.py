"""The blind-coverage front door: environment + start + (r, θ) -> graph -> plans -> CCR report.

Each stage is a plain function from one value to the next (C-space, nodes, graph, plan); this
module only strings them together, snaps the start onto the C-space boundary, picks the start
node and measures the certainly covered region of each plan against W and against the bound.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from mission_planner.blind.cspace import Boundary, CSpace, configuration_space
from mission_planner.blind.graph import (
    Layer,
    MotionGraph,
    Nodes,
    build_graph,
    make_nodes,
    scaled_layers,
)
from mission_planner.blind.motion import coverable_region, motion_ccrs
from mission_planner.blind.planner import PLANNERS, BlindPlan, make_plan, reachability
from mission_planner.blind.raster import Grid, make_grid
from mission_planner.errors import InvalidGeometry, InvalidOption

__all__ = [
    "BlindResult",
    "PlanReport",
    "Prepared",
    "StartPoint",
    "plan_blind",
    "plan_ccr",
    "prepare",
    "snap_start",
]

ProgressCallback = Callable[[str, float], None]


@dataclass(frozen=True)
class StartPoint:
    """The start as given, and where it sits on the C-space boundary (edge, arc length)."""

    given_xy_m: tuple[float, float]
    xy_m: tuple[float, float]
    edge: int
    s_m: float
    snap_m: float


@dataclass(frozen=True)
class Prepared:
    """What every θ shares: the C-space, the snapped start and the nodes (start nodes first)."""

    cspace: CSpace
    start: StartPoint
    n_start_nodes: int
    nodes: Nodes


@dataclass(frozen=True)
class PlanReport:
    """One planner's plan and its certainly covered region, as fractions of W and the bound."""

    planner: str
    plan: BlindPlan
    ccr: Polygon | shapely.MultiPolygon
    ccr_fraction: float
    ccr_fraction_of_bound: float
    time_s: float

    @property
    def n_actions(self) -> int:
        return self.plan.n_actions

    def actions_rad(self, graph: MotionGraph) -> np.ndarray:
        return graph.action_rad[self.plan.edges]


@dataclass(frozen=True)
class BlindResult:
    """Everything one (environment, r, θ) run produced."""

    radius_m: float
    theta_deg: float
    start: StartPoint
    start_node: int
    cspace: CSpace
    graph: MotionGraph
    grid: Grid
    bound_region: Polygon | shapely.MultiPolygon
    bound_fraction: float
    plans: dict[str, PlanReport]
    graph_time_s: float


def snap_start(boundary: Boundary, xy: tuple[float, float], radius_m: float) -> StartPoint:
    """Put the start on the nearest C-space edge, away from its ends; it must lie within r.

    The robot starts touching a wall, so its centre is on the C-space boundary; a point given
    on the wall itself (r away) or at the centre is accepted, anything farther is an error.
    """
    pt = np.asarray(xy, dtype=float)
    ab = boundary.b - boundary.a
    t = np.clip(np.einsum("ij,ij->i", pt - boundary.a, ab) / boundary.length**2, 0.0, 1.0)
    foot = boundary.a + ab * t[:, None]
    dist = np.hypot(*(foot - pt).T)
    best = float(dist.min())
    if best > radius_m * (1 + 1e-9) + 1e-9 * boundary.scale:
        near_pt = foot[int(np.argmin(dist))]
        raise InvalidOption(
            f"start ({xy[0]:g}, {xy[1]:g}) is {best:.3g} m from where the robot's centre can "
            f"touch a wall; give a point within r = {radius_m:g} m of the C-space boundary "
            f"(e.g. ({near_pt[0]:.3f}, {near_pt[1]:.3f}))"
        )
    # Among equally near edges (a vertex), take the longest: it gives the start more room.
    near = np.flatnonzero(dist <= best + 1e-9 * boundary.scale)
    k = int(near[np.argmax(boundary.length[near])])
    m = max(1e-3 * radius_m, 1e-5 * boundary.scale)
    length = float(boundary.length[k])
    if length <= 4 * m:
        raise InvalidOption(
            f"start ({xy[0]:g}, {xy[1]:g}) is on a boundary piece too short to stand on"
        )
    s = float(np.clip(t[k] * length, 2 * m, length - 2 * m))
    p = boundary.a[k] + boundary.unit[k] * s
    return StartPoint((float(xy[0]), float(xy[1])), (float(p[0]), float(p[1])), k, s, best)


def _start_segments(
    boundary: Boundary, start: StartPoint, layers: Sequence[Layer], radius_m: float
) -> list[tuple[int, float, float]]:
    """Candidate start nodes: one per layer length, holding the start point, on its edge."""
    m = max(1e-3 * radius_m, 1e-5 * boundary.scale)
    length = float(boundary.length[start.edge])
    out = []
    for ln in sorted({layer.length_m for layer in layers}, reverse=True) + [0.4 * radius_m]:
        ln = min(ln, length - 2 * m)
        s0 = float(np.clip(start.s_m - ln / 2, m, length - m - ln))
        out.append((start.edge, s0, s0 + ln))
    return list(dict.fromkeys(out))


def prepare(
    environment: Polygon,
    start_xy_m: tuple[float, float],
    radius_m: float,
    *,
    layers: Sequence[Layer] | None = None,
    quad_segs: int = 32,
) -> Prepared:
    """C-space, snapped start and nodes (with the candidate start nodes first), shared by all θ."""
    cspace = configuration_space(environment, radius_m, start_xy_m=start_xy_m, quad_segs=quad_segs)
    if not cspace.polygon.buffer(radius_m * 1.001).contains(Point(start_xy_m)):
        raise InvalidGeometry(
            f"start ({start_xy_m[0]:g}, {start_xy_m[1]:g}) is not inside the environment"
        )
    start = snap_start(cspace.boundary, start_xy_m, radius_m)
    lay = tuple(layers) if layers is not None else scaled_layers(radius_m)
    extra = _start_segments(cspace.boundary, start, lay, radius_m)
    nodes = make_nodes(cspace.boundary, lay, radius_m, extra=extra)
    return Prepared(cspace, start, len(extra), nodes)


def plan_ccr(graph: MotionGraph, plan: BlindPlan, radius_m: float) -> Polygon:
    """Exact certainly covered region of a plan: the union of its motions' regions."""
    ids = np.unique(plan.edges)
    if ids.size == 0:
        return Polygon()
    src = graph.src[ids]
    parts = motion_ccrs(
        graph.nodes.p[src],
        graph.nodes.q[src],
        graph.land_left[ids],
        graph.land_right[ids],
        radius_m,
    )
    return shapely.union_all(parts[~shapely.is_empty(parts)])


def plan_blind(
    environment: Polygon,
    start_xy_m: tuple[float, float],
    *,
    radius_m: float,
    theta_deg: float,
    planners: Sequence[str] = ("thesis", "greedy"),
    layers: Sequence[Layer] | None = None,
    cell_m: float | None = None,
    quad_segs: int = 32,
    prepared: Prepared | None = None,
    progress: ProgressCallback | None = None,
) -> BlindResult:
    """Build the motion graph for θ and plan with each of ``planners``.

    ``cell_m`` is the planners' bookkeeping raster (default r / 4); the reported CCR is exact.
    ``prepared`` reuses :func:`prepare`'s output across several θ.
    """
    if not (isinstance(theta_deg, int | float) and 0 < theta_deg < 45):
        raise InvalidOption(f"theta_max must be in (0, 45) degrees, got {theta_deg!r}")
    for name in planners:
        if name not in PLANNERS:
            raise InvalidOption(
                f"unknown blind planner {name!r}; choose one of {', '.join(sorted(PLANNERS))}"
            )
    if prepared is None:
        prepared = prepare(environment, start_xy_m, radius_m, layers=layers, quad_segs=quad_segs)
    cspace, start, n_start, nodes = (
        prepared.cspace,
        prepared.start,
        prepared.n_start_nodes,
        prepared.nodes,
    )
    theta = math.radians(theta_deg)
    t0 = time.perf_counter()
    graph = build_graph(cspace.boundary, nodes, theta, progress=progress)
    graph_time = time.perf_counter() - t0
    # The start node: the candidate from which most nodes can be reached and left for home.
    scores = []
    for k in range(n_start):
        reach = reachability(graph, k)
        both = int(np.count_nonzero((reach.dist_from >= 0) & (reach.dist_to >= 0)))
        scores.append((both, -k))
    start_node = -max(scores)[1]
    grid = make_grid(environment, cell_m if cell_m is not None else radius_m / 4)
    bound = coverable_region(environment, radius_m, theta)
    area = environment.area
    reports = {}
    for name in planners:
        t1 = time.perf_counter()
        plan = make_plan(graph, grid, radius_m, start_node, name)
        ccr = plan_ccr(graph, plan, radius_m).intersection(environment)
        reports[name] = PlanReport(
            name,
            plan,
            ccr,
            ccr.area / area,
            ccr.intersection(bound).area / bound.area if bound.area > 0 else 0.0,
            time.perf_counter() - t1,
        )
    return BlindResult(
        float(radius_m),
        float(theta_deg),
        start,
        start_node,
        cspace,
        graph,
        grid,
        bound,
        bound.area / area,
        reports,
        graph_time,
    )
