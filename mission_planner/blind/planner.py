"""Coverage plans on the motion graph: round trips from the start node (thesis Algorithm 5) and
a lazy greedy by remaining new coverage with a shortening pass (the thesis's Algorithm 6 idea).

Every plan is a sequence of graph edges that starts and ends at the start node; each round trip
is shortest start -> source, the coverage edge, shortest target -> start. A round trip's
coverage is the union of the covered regions of *all* its motions, transit ones included.
Planners are plain functions chosen by name through ``PLANNERS``.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mission_planner.blind.graph import MotionGraph
from mission_planner.blind.raster import Grid, ccr_cells
from mission_planner.errors import InfeasiblePlan, InvalidOption

__all__ = [
    "PLANNERS",
    "BlindPlan",
    "Reach",
    "make_plan",
    "plan_greedy",
    "plan_thesis",
    "reachability",
    "shorten",
]


@dataclass(frozen=True)
class BlindPlan:
    """A plan: graph edge ids in execution order, cut into round trips from the start node."""

    planner: str
    start_node: int
    edges: np.ndarray  # (K,) graph edge ids
    trip_bounds: np.ndarray  # (T + 1,) trip k is edges[trip_bounds[k]:trip_bounds[k + 1]]
    coverage_edges: np.ndarray  # (T,) the edge each trip was taken for

    @property
    def n_actions(self) -> int:
        return int(self.edges.size)

    @property
    def n_trips(self) -> int:
        return int(self.coverage_edges.size)

    def trips(self) -> list[np.ndarray]:
        """The round trips, each an array of edge ids."""
        b = self.trip_bounds
        return [self.edges[b[k] : b[k + 1]] for k in range(self.n_trips)]


@dataclass(frozen=True)
class Reach:
    """Breadth-first trees to and from the start node (fewest actions)."""

    start: int
    dist_from: np.ndarray  # (N,) actions from the start to the node, -1 if unreachable
    pred_edge: np.ndarray  # (N,) last edge of a shortest path start -> node
    dist_to: np.ndarray  # (N,) actions from the node back to the start, -1 if none
    succ_edge: np.ndarray  # (N,) first edge of a shortest path node -> start

    def path_from_start(self, graph: MotionGraph, node: int) -> list[int]:
        """Edge ids of a shortest path start -> ``node``."""
        out = []
        while node != self.start:
            e = int(self.pred_edge[node])
            out.append(e)
            node = int(graph.src[e])
        return out[::-1]

    def path_to_start(self, graph: MotionGraph, node: int) -> list[int]:
        """Edge ids of a shortest path ``node`` -> start."""
        out = []
        while node != self.start:
            e = int(self.succ_edge[node])
            out.append(e)
            node = int(graph.dst[e])
        return out


def _gather(offsets: np.ndarray, order: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Concatenated CSR rows of ``nodes``."""
    lo = offsets[nodes]
    cnt = offsets[nodes + 1] - lo
    base = np.repeat(lo - (np.cumsum(cnt) - cnt), cnt)
    return order[base + np.arange(int(cnt.sum()))]


def reachability(graph: MotionGraph, start: int) -> Reach:
    """Shortest paths (in actions) from the start node to every node and back (BFS both ways)."""
    n = graph.nodes.size
    res = []
    for forward in (True, False):
        off, order = graph.out_csr() if forward else graph.in_csr()
        far = graph.dst if forward else graph.src
        dist = np.full(n, -1, dtype=np.int64)
        via = np.full(n, -1, dtype=np.int64)
        dist[start] = 0
        frontier = np.array([start])
        d = 0
        while frontier.size:
            eids = _gather(off, order, frontier)
            nxt = far[eids]
            new = dist[nxt] < 0
            nodes, first = np.unique(nxt[new], return_index=True)
            d += 1
            dist[nodes] = d
            via[nodes] = eids[new][first]
            frontier = nodes
        res.append((dist, via))
    return Reach(start, res[0][0], res[0][1], res[1][0], res[1][1])


class _Coverage:
    """Raster cells of every usable edge's CCR, computed once (CSR, int32); other edges' cells
    (transit edges that cannot serve as coverage edges) are computed on demand and cached."""

    def __init__(self, graph: MotionGraph, grid: Grid, radius_m: float, usable: np.ndarray) -> None:
        self.graph = graph
        self.grid = grid
        self.radius_m = radius_m
        self.row = np.full(graph.size, -1, dtype=np.int64)
        self.row[usable] = np.arange(usable.size)
        offs, parts = [np.zeros(1, dtype=np.int64)], []
        total = 0
        for lo in range(0, usable.size, 8192):
            off, cells = self.batch(usable[lo : lo + 8192])
            offs.append(off[1:] + total)
            parts.append(cells.astype(np.int32))
            total += cells.size
        self.offsets = np.concatenate(offs)
        self.cells_flat = np.concatenate(parts) if parts else np.zeros(0, dtype=np.int32)
        self._cache: dict[int, np.ndarray] = {}

    def batch(self, eids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cells of the CCRs of edges ``eids``, freshly computed (CSR)."""
        g = self.graph
        return ccr_cells(
            self.grid,
            g.nodes.p[g.src[eids]],
            g.land_left[eids],
            g.nodes.q[g.src[eids]],
            g.land_right[eids],
            self.radius_m,
        )

    def counts(self, eids: np.ndarray) -> np.ndarray:
        """Number of cells of each (usable) edge's CCR."""
        r = self.row[eids]
        return self.offsets[r + 1] - self.offsets[r]

    def cells(self, e: int) -> np.ndarray:
        """Cells of edge ``e``'s CCR."""
        r = self.row[e]
        if r >= 0:
            return self.cells_flat[self.offsets[r] : self.offsets[r + 1]]
        got = self._cache.get(e)
        if got is None:
            _, got = self.batch(np.array([e]))
            self._cache[e] = got
        return got

    def new_counts(self, eids: np.ndarray, covered: np.ndarray) -> np.ndarray:
        """Cells of each (usable) edge's CCR not yet covered."""
        r = self.row[eids]
        cat = _gather(self.offsets, self.cells_flat, r)
        cnt = self.offsets[r + 1] - self.offsets[r]
        owner = np.repeat(np.arange(r.size), cnt)
        return np.bincount(owner, weights=~covered[cat], minlength=r.size).astype(np.int64)

    def trip_cells(self, trip: list[int] | np.ndarray) -> np.ndarray:
        """Cells covered by any motion of a round trip."""
        return np.unique(np.concatenate([self.cells(int(e)) for e in trip]))


def _usable_edges(graph: MotionGraph, reach: Reach) -> np.ndarray:
    ok = (reach.dist_from[graph.src] >= 0) & (reach.dist_to[graph.dst] >= 0)
    return np.flatnonzero(ok)


def _trip(graph: MotionGraph, reach: Reach, e: int) -> list[int]:
    s, t = int(graph.src[e]), int(graph.dst[e])
    return [*reach.path_from_start(graph, s), e, *reach.path_to_start(graph, t)]


def _assemble(name: str, start: int, trips: list[list[int]], cover: list[int]) -> BlindPlan:
    lengths = [len(t) for t in trips]
    bounds = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    edges = np.array([e for t in trips for e in t], dtype=np.int64)
    return BlindPlan(name, start, edges, bounds, np.array(cover, dtype=np.int64))


def plan_thesis(
    graph: MotionGraph,
    grid: Grid,
    radius_m: float,
    start: int,
    *,
    min_new_cells: int = 1,
) -> BlindPlan:
    """Algorithm 5: every usable edge, in graph order, whose CCR adds something new gets a
    round trip start -> edge -> start."""
    reach = reachability(graph, start)
    usable = _usable_edges(graph, reach)
    cov = _Coverage(graph, grid, radius_m, usable)
    covered = np.zeros(grid.size, dtype=bool)
    trips: list[list[int]] = []
    chosen: list[int] = []
    for e in usable:
        mine = cov.cells(int(e))
        if np.count_nonzero(~covered[mine]) < min_new_cells:
            continue
        trip = _trip(graph, reach, int(e))
        for t in trip:
            covered[cov.cells(t)] = True
        trips.append(trip)
        chosen.append(int(e))
    return _assemble("thesis", start, trips, chosen)


def plan_greedy(
    graph: MotionGraph,
    grid: Grid,
    radius_m: float,
    start: int,
    *,
    min_new_cells: int = 1,
    batch: int = 32,
    shortening: bool = True,
    per_action: bool = False,
) -> BlindPlan:
    """Lazy greedy: repeatedly take the round trip with the largest *remaining* new coverage.

    The score of an edge is the number of not-yet-covered cells of its own CCR (the trip's
    transit motions add theirs as a bonus). Scores only shrink as coverage grows, so stale heap
    keys are upper bounds: pop a batch, re-score it, and take the best if it still beats every
    remaining key. Then :func:`shorten` drops trips that the others make redundant.
    ``per_action`` scores by new cells per action of the round trip instead (cheap trips
    first), which is what the ``"greedy"`` planner uses; see ``PLANNERS``.
    """
    reach = reachability(graph, start)
    usable = _usable_edges(graph, reach)
    cov = _Coverage(graph, grid, radius_m, usable)
    covered = np.zeros(grid.size, dtype=bool)
    trips: list[list[int]] = []
    chosen: list[int] = []
    cost = (reach.dist_from[graph.src] + 1 + reach.dist_to[graph.dst]).astype(float)

    def score(gain: np.ndarray, eids: np.ndarray) -> np.ndarray:
        return gain / cost[eids] if per_action else gain.astype(float)

    keys = score(cov.counts(usable), usable)
    heap = [(-float(k), int(e)) for k, e in zip(keys, usable, strict=True)]
    heapq.heapify(heap)
    while heap:
        popped = [heapq.heappop(heap) for _ in range(min(batch, len(heap)))]
        eids = np.array([e for _, e in popped])
        gains = cov.new_counts(eids, covered)
        alive = gains >= min_new_cells
        if not alive.any():
            continue
        scores = np.where(alive, score(gains, eids), -np.inf)
        best = int(np.argmax(scores))
        rest_top = -heap[0][0] if heap else -np.inf
        take = scores[best] >= rest_top
        if take:
            trip = _trip(graph, reach, int(eids[best]))
            for t in trip:
                covered[cov.cells(t)] = True
            trips.append(trip)
            chosen.append(int(eids[best]))
        for k, e in enumerate(eids):
            if alive[k] and (not take or k != best):
                heapq.heappush(heap, (-float(scores[k]), int(e)))
    plan = _assemble("greedy", start, trips, chosen)
    return shorten(plan, cov) if shortening else plan


def shorten(plan: BlindPlan, cov: _Coverage) -> BlindPlan:
    """Drop round trips whose every covered cell other kept trips also cover (longest first)."""
    trips = plan.trips()
    cells = [cov.trip_cells(t) for t in trips]
    count = np.zeros(cov.grid.size, dtype=np.int64)
    for c in cells:
        count[c] += 1
    keep = np.ones(len(trips), dtype=bool)
    for k in sorted(range(len(trips)), key=lambda i: (-len(trips[i]), i)):
        if np.all(count[cells[k]] >= 2):
            keep[k] = False
            count[cells[k]] -= 1
    kept = [list(map(int, t)) for t, ok in zip(trips, keep, strict=True) if ok]
    cover = [int(e) for e, ok in zip(plan.coverage_edges, keep, strict=True) if ok]
    return _assemble(plan.planner, plan.start_node, kept, cover)


Planner = Callable[..., BlindPlan]

PLANNERS: dict[str, Planner] = {"thesis": plan_thesis, "greedy": plan_greedy}


def make_plan(
    graph: MotionGraph, grid: Grid, radius_m: float, start: int, method: str = "greedy", **kw
) -> BlindPlan:
    """Plan with the planner registered under ``method``."""
    try:
        planner = PLANNERS[method]
    except KeyError:
        raise InvalidOption(
            f"unknown blind planner {method!r}; choose one of {', '.join(sorted(PLANNERS))}"
        ) from None
    plan = planner(graph, grid, radius_m, start, **kw)
    if plan.n_trips == 0:
        raise InfeasiblePlan(
            "no round trip from the start node covers anything: the start segment has no safe "
            "way out and back; put the start on a longer straight wall or lower theta_max"
        )
    return plan
