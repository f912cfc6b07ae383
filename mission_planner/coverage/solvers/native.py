"""Native GTSP solver: iterated local search over the cluster order, vertices chosen exactly by DP.

The search state is a cyclic order of clusters with one chosen vertex per cluster. Moves are
all valid for asymmetric costs, and each is scored exactly on the current vertices:

* **or-opt**: move a segment of 1-2 clusters, forward or reversed, between two clusters near
  its ends, with the best vertices for its new neighbours (for two clusters, the best pair).
  Where reversing a run changes its cost (ATSP-like weights), segments of 3 are moved too,
  with their end vertices re-chosen: there 2-opt helps less, and on GTSPLIB the longer
  segments pay for their search time only in that case (measured).
* **2-opt**: reverse a segment in place. Under asymmetry the reversed inner arcs cost
  differently, and prefix sums of the reversed arc costs give them in O(1). Two vertex choices
  are scored for the inner clusters: the same vertices, and for 2-vertex clusters the other
  vertex. A coverage pass driven the other way is that other vertex, and for Dubins weights
  reversing a run of passes and flipping each one costs the same inside the run.

Candidate moves come only from K-nearest cluster lists (K = 10, built on the cluster-contracted
matrix), so one move evaluation costs O(K). A don't-look queue holds the clusters whose
surroundings changed, so after a perturbation only the touched region is searched again. After
each local search the **cluster optimisation** DP (Fischetti et al.; Karapetyan & Gutin) finds
the best vertex of every cluster for the current order exactly. It is a shortest path through
the layered graph of the order, from each vertex of the smallest cluster as the anchor. If it
changes anything, the local search runs again from the changed clusters. The DP costs
O(|anchor| * sum |C_i| |C_i+1|), which is about 8m operations for coverage, so it runs in full
after every descent. Incremental bookkeeping would save little there.

Perturbations alternate between a local double bridge (two adjacent segments swapped: the
classic asymmetric kick, no reversal) and random removal + best reinsertion (a few clusters
near one another, or a run of them, taken out and put back greedily with their best vertex,
as in GLNS). A perturbed tour replaces the current one when it is no worse than the current
cost plus a small threshold. The walk goes back to the best tour after a stretch with no
improvement.

Missing arcs (``np.inf``) are replaced by a cost larger than any finite tour, so the search
drives them out by itself. A tour that still uses one at the end raises
:class:`~mission_planner.errors.SolverGaveUp`, and a proof that none can exist (the assignment
bound is infinite) raises :class:`~mission_planner.errors.InfeasiblePlan`. Up to
``_BRUTE_FORCE_MAX`` clusters every order is enumerated and the answer is proved optimal.

The numba kernels are compiled once and cached on disk (``cache=True``). The first call on a
machine compiles them (about 20 s on a laptop core; :func:`warm_up` does it ahead). The time
limit counts from the call: compiling, the construction and the first descent included. Those
always run to the end, so that a tour comes back however short the limit; the perturbations
stop at it. The kernels run in chunks of iterations between time checks. Their random numbers
come from a private xorshift generator, so one seed with one ``max_iterations`` always gives
the same tour.
"""

from __future__ import annotations

import itertools
import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from mission_planner.coverage.smallest import nearest_per_row
from mission_planner.coverage.solvers.lower_bound import (
    assignment_bound,
    cluster_distance_matrix,
)
from mission_planner.coverage.solvers.native_kernels import (
    cluster_opt,
    construct,
    descend,
    finite_extent,
    ils,
    seed_tour,
)
from mission_planner.coverage.solvers.problem import (
    GtspProblem,
    GtspSolution,
    ProgressCallback,
    tour_cost,
)
from mission_planner.errors import InfeasiblePlan, InvalidOption, SolverGaveUp

__all__ = ["solve", "use_cores", "warm_up"]

_K = 10  # neighbour-list length (clusters)
_MAX_SEGMENT = 2  # longest or-opt segment where a reversal costs what the forward run costs ...
_MAX_SEGMENT_ASYMMETRIC = 3  # ... and where it does not (then 2-opt helps less; measured)
_REVERSAL_ASYMMETRY = 0.01  # mean |w[u,v] - w[tw v, tw u]| / mean w above which costs count as
# direction-dependent
_BRUTE_FORCE_MAX = 7  # clusters up to which every order is tried (6! = 720 orders)
_CHUNK_S = 0.05  # target seconds per kernel call between time checks
_FULL_SCAN_MAX = 400  # clusters up to which reinsertion scans every position
_MAX_WALKS = 2  # independent walks run side by side (one per core, at most this many)
_walk_cores: int | None = None  # cores this process may use for walks (None: all; see use_cores)
_PARALLEL_MIN_CLUSTERS = 200  # clusters from which a second walk pays for its thread

# Kernel parameters, packed into one float array (see ils for their use).
_P_DOUBLE_BRIDGE = 0.3  # share of perturbations that are a local double bridge
_DB_MAX_SEGMENT = 50  # longest segment a double bridge moves
_REMOVE_MAX = 30  # most clusters one removal perturbation takes out
_ACCEPT = 0.02  # accept a tour up to this share of an average arc above the current one
_RESTART = 2000  # iterations without a new best before the walk returns to the best tour


def solve(
    problem: GtspProblem,
    *,
    time_limit_s: float = 10.0,
    seed: int = 0,
    progress: ProgressCallback | None = None,
    max_iterations: int | None = None,
    initial: np.ndarray | None = None,
) -> GtspSolution:
    """Best tour found by iterated local search within ``time_limit_s`` (or ``max_iterations``).

    The construction and the first descent always run to the end, so a tour comes back even
    when the limit is very short. ``max_iterations`` counts perturbations. With it set, and a
    time limit that is not reached, the result depends only on ``seed``. ``lower_bound`` is
    the assignment bound from :mod:`.lower_bound`. ``initial`` (vertex ids, one per cluster,
    in visiting order) replaces the construction: the search starts from that tour, so the
    answer is never longer (a warm start, e.g. the last tour after its weights changed).
    """
    t_call = time.perf_counter()
    if time_limit_s <= 0:
        raise InvalidOption(f"time limit must be > 0 s, got {time_limit_s}")
    if max_iterations is not None and max_iterations < 0:
        raise InvalidOption(f"max_iterations must be >= 0, got {max_iterations}")
    m = problem.n_clusters
    if m == 1:
        return _single_cluster(problem, t_call)
    if m > _BRUTE_FORCE_MAX:
        warm_up()
    start = None if initial is None else _initial_order(problem, initial)
    return _search(problem, time_limit_s, seed, progress, max_iterations, t_call, start)


def _initial_order(problem: GtspProblem, initial: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The warm-start tour as (vertices, their clusters), checked: every cluster once."""
    verts = np.asarray(initial, dtype=np.int64).ravel()
    ok = verts.size == problem.n_clusters and bool(
        np.all((verts >= 0) & (verts < problem.n_vertices))
    )
    clusters = problem.cluster_of()[verts] if ok else verts
    if not ok or np.unique(clusters).size != problem.n_clusters:
        raise InvalidOption(
            f"initial tour must visit each of the {problem.n_clusters} clusters once, by one of "
            "its vertices"
        )
    return verts, clusters.astype(np.int64)


def _search(
    problem: GtspProblem,
    time_limit_s: float,
    seed: int,
    progress: ProgressCallback | None,
    max_iterations: int | None,
    t_call: float,
    start: tuple[np.ndarray, np.ndarray] | None = None,
) -> GtspSolution:
    m = problem.n_clusters
    t0 = t_call  # the budget counts compiling, the construction and the first descent
    dist = cluster_distance_matrix(problem)
    # an O(m^3) proof each time is a lazy round's largest setup cost: reuse one (see problem)
    known = problem.known_lower_bound
    bound = assignment_bound(dist) if known is None else known
    if not np.isfinite(bound):
        raise InfeasiblePlan(
            f"no tour exists over these {m} clusters: the missing arcs leave some cluster "
            "without a way in or out (or no cyclic order at all); relax the graph reduction"
        )
    w, big = _finite_weights(problem.weights)
    cstart, cmem = _csr(problem)
    if m <= _BRUTE_FORCE_MAX:
        verts, cost = _enumerate(w, cstart, cmem, m)
        if cost >= big:
            raise InfeasiblePlan(
                f"no tour exists over these {m} clusters: every cluster order was tried and "
                "each needs a removed arc; relax the graph reduction"
            )
        return _finish(problem, verts, "optimal", None, t_call, big, cost)

    twin = _twins(problem, cstart, cmem)
    nb, nbd = _neighbour_lists(dist, min(_K, m - 1))
    row_min = dist.min(axis=1)
    mean_arc = float(np.mean(row_min[np.isfinite(row_min)]))
    eps = 1e-9 * max(abs(mean_arc), 1e-12)
    params = np.array(  # indexed by the KICK_P..SEGMENT_MAX slots of native_kernels
        [
            _P_DOUBLE_BRIDGE,
            float(min(_DB_MAX_SEGMENT, max(1, (m - 1) // 3))),
            float(max(1, min(_REMOVE_MAX, m // 4))),
            _ACCEPT * abs(mean_arc),
            float(_RESTART),
            eps,
            1.0 if m <= _FULL_SCAN_MAX else 0.0,
            1.0 if bool(np.any(twin != np.arange(len(twin)))) else 0.0,
            float(np.argmin(np.diff(cstart))),  # DP anchor: a smallest cluster
            float(
                _MAX_SEGMENT_ASYMMETRIC
                if _reversal_asymmetry(w, twin) > _REVERSAL_ASYMMETRY
                else _MAX_SEGMENT
            ),
        ]
    )
    arrays = (w, cstart, cmem, twin, nb, nbd, params)
    walk = _Walk(arrays, problem.n_vertices, bound + eps, big, time_limit_s, t0, max_iterations)
    n_walks = _walks(m, max_iterations)
    if n_walks == 1:
        st = walk.run(seed, start, progress)
    else:  # one walk per core, each from its own seed; the first reports progress
        with ThreadPoolExecutor(n_walks) as pool:
            runs = list(
                pool.map(
                    lambda k: walk.run(seed + k, start, progress if k == 0 else None),
                    range(n_walks),
                )
            )
        st = min(runs, key=lambda r: r.costs[1])  # the first of equal ones: deterministic
    status = "optimal" if st.costs[1] <= bound + eps else "feasible"
    return _finish(problem, st.best[1], status, bound, t_call, big, float(st.costs[1]))


def use_cores(n: int | None) -> None:
    """Let this process's solves run walks on ``n`` cores (None: all of them). A pool of
    solver processes gives each one core, so that walks do not compete for the same cores."""
    global _walk_cores
    _walk_cores = n


def _walks(m: int, max_iterations: int | None) -> int:
    """Independent walks to run side by side: one per core (at most ``_MAX_WALKS``) on
    instances big enough to pay for a thread, or one."""
    if m < _PARALLEL_MIN_CLUSTERS:
        return 1
    return max(1, min(_MAX_WALKS, _walk_cores or os.cpu_count() or 1))


class _Walk:
    """One instance's search: construction (or the warm start), descent, then perturbations
    until the time limit, the iteration limit or the lower bound."""

    def __init__(
        self,
        arrays: tuple,
        n_vertices: int,
        stop_at: float,
        big: float,
        time_limit_s: float,
        t0: float,
        max_iterations: int | None,
    ) -> None:
        self.arrays, self.n_vertices, self.stop_at, self.big = arrays, n_vertices, stop_at, big
        self.time_limit_s, self.t0, self.max_iterations = time_limit_s, t0, max_iterations

    def run(
        self,
        seed: int,
        start: tuple[np.ndarray, np.ndarray] | None,
        progress: ProgressCallback | None,
    ) -> _State:
        w, cstart, cmem, twin, nb, _, params = self.arrays
        st = _State(self.n_vertices, len(cstart) - 1, seed)
        if start is None:
            construct(w, cstart, cmem, twin, nb, params, st.tour, st.arcs, *st.links[:3], st.rng)
        else:
            seed_tour(w, twin, *start, st.tour, st.arcs, *st.links[:3])
        st.queue_all()
        st.start_walk(descend(*self.arrays, *st.search, *st.dp))
        done = 0
        chunk = 1
        limit = self.max_iterations if self.max_iterations is not None else np.iinfo(np.int64).max
        while done < limit:
            elapsed = time.perf_counter() - self.t0
            if elapsed >= self.time_limit_s or st.costs[1] <= self.stop_at:
                break
            n = int(min(chunk, limit - done))
            c0 = time.perf_counter()
            ils(n, done, *self.arrays, *st.search, *st.dp, *st.links, *st.walk)
            done += n
            spent = max(time.perf_counter() - c0, 1e-6)
            remaining = self.time_limit_s - (time.perf_counter() - self.t0)
            chunk = int(max(1, min(chunk * 4, n * _CHUNK_S / spent, n * remaining / spent)))
            if progress is not None:
                frac = max(
                    (time.perf_counter() - self.t0) / self.time_limit_s, done / max(limit, 1)
                )
                best = float(st.costs[1])
                progress(min(1.0, frac), best if best < self.big else None)
        return st


def warm_up() -> None:
    """Compile the kernels now (or load them from the on-disk cache), once per process: run
    them on a tiny instance. A solve calls it first, within its time limit; a caller with
    several timed solves ahead (a test suite, a batch) calls it before them."""
    if ils.signatures:
        return
    n = 2 * (_BRUTE_FORCE_MAX + 2)
    w = np.random.default_rng(0).random((n, n))
    problem = GtspProblem(weights=w, clusters=tuple(np.arange(n).reshape(-1, 2)))
    _search(problem, 60.0, 0, None, 4, time.perf_counter())
    warm = np.arange(0, n, 2, dtype=np.int64)  # a warm start compiles its own kernel
    _search(problem, 60.0, 0, None, 4, time.perf_counter(), (warm, warm // 2))


class _State:
    """The kernels' working arrays, allocated once per solve, in the groups the kernels take
    (see the layout note above the kernels)."""

    def __init__(self, n_vertices: int, m: int, seed: int) -> None:
        i64 = np.int64
        self.tour = np.empty((3, m), i64)  # cluster by position, vertex by position, position
        self.arcs = np.empty((4, m))
        self.queue = np.zeros(m + 1, i64)
        self.inq = np.zeros(m, np.bool_)
        prefix = np.zeros((3, m + 1))
        self.search = (self.tour, self.arcs, prefix, np.empty((2, m), i64), np.empty((4, m)))
        self.search += (self.queue, self.inq)
        self.dp = (np.empty(n_vertices), np.empty(n_vertices, i64), np.empty(m, i64))
        self.links = (
            np.empty((4, m), i64),  # next, previous, vertex, removal list (by cluster)
            np.zeros(m, np.bool_),  # removed
            np.empty((4, m)),  # arc costs, by cluster
            np.empty(3 * m, i64),  # dirty clusters
        )
        self.best = np.empty((2, m), i64)
        self.costs = np.zeros(3)  # current cost, best cost, iteration of the last new best
        self.rng = np.array([_seed_state(seed)], dtype=np.uint64)
        self.walk = (np.empty((2, m), i64), np.empty((4, m)), self.best, np.empty((4, m)))
        self.walk += (self.costs, self.rng)

    def queue_all(self) -> None:
        m = self.tour.shape[1]
        self.queue[:m] = self.tour[0, ::-1]
        self.queue[m] = m
        self.inq[:] = True

    def start_walk(self, cost: float) -> None:
        """The descended tour becomes both the current and the best one."""
        cur, cur_a, best, best_a = self.walk[:4]
        for o, a in ((cur, cur_a), (best, best_a)):
            o[:] = self.tour[:2]
            a[:] = self.arcs
        self.costs[:] = (cost, cost, 0.0)


def _seed_state(seed: int) -> np.uint64:
    # splitmix64 of the seed: any seed (0 included) gives a non-zero xorshift state
    z = (int(seed) + 0x9E3779B97F4A7C15) & 0xFFFFFFFFFFFFFFFF
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
    z ^= z >> 31
    return np.uint64(z or 1)


def _single_cluster(problem: GtspProblem, t0: float) -> GtspSolution:
    members = np.asarray(problem.clusters[0], dtype=np.int64)
    loops = problem.weights[members, members]
    best = int(np.argmin(loops))
    if not np.isfinite(loops[best]):
        raise InfeasiblePlan("the only cluster has no finite self-loop, so no tour exists")
    return GtspSolution(
        tour=members[best : best + 1],
        cost=float(loops[best]),
        status="optimal",
        lower_bound=float(loops[best]),
        solve_time_s=time.perf_counter() - t0,
        solver="native",
    )


def _finish(
    problem: GtspProblem,
    verts: np.ndarray,
    status: str,
    bound: float | None,
    t0: float,
    big: float,
    search_cost: float,
) -> GtspSolution:
    cluster = problem.cluster_of()
    tour = np.asarray(verts, dtype=np.int64)
    first = int(np.flatnonzero(cluster[tour] == 0)[0])
    tour = np.roll(tour, -first)
    cost = tour_cost(problem.weights, tour)
    if not np.isfinite(cost) or search_cost >= big:
        raise SolverGaveUp(
            f"the native solver found no tour over {problem.n_clusters} clusters that avoids "
            "the removed arcs; allow more time (--time-limit) or use a less restrictive --graph"
        )
    return GtspSolution(
        tour=tour,
        cost=cost,
        status=status,  # type: ignore[arg-type]
        lower_bound=cost if bound is None else bound,  # None: optimality was proved
        solve_time_s=time.perf_counter() - t0,
        solver="native",
    )


def _finite_weights(weights: np.ndarray) -> tuple[np.ndarray, float]:
    """The weights as C-contiguous float64 with missing arcs priced above any finite tour.

    Copies only when the input has missing arcs (or another dtype/layout): the planner's
    matrices can be hundreds of MB.
    """
    w = np.ascontiguousarray(weights, dtype=np.float64)
    top, n_missing = finite_extent(w)
    big = (top + 1.0) * (w.shape[0] + 1) * 4.0
    if n_missing:
        w = np.where(np.isfinite(w), w, big)
    return w, big


def _csr(problem: GtspProblem) -> tuple[np.ndarray, np.ndarray]:
    sizes = np.array([len(c) for c in problem.clusters], dtype=np.int64)
    cstart = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    cmem = np.concatenate([np.asarray(c, dtype=np.int64) for c in problem.clusters])
    return cstart, cmem


def _twins(problem: GtspProblem, cstart: np.ndarray, cmem: np.ndarray) -> np.ndarray:
    """The other vertex of every 2-vertex cluster (a pass driven the other way); else itself."""
    twin = np.arange(problem.n_vertices, dtype=np.int64)
    pairs = np.flatnonzero(np.diff(cstart) == 2)
    a, b = cmem[cstart[pairs]], cmem[cstart[pairs] + 1]
    twin[a], twin[b] = b, a
    return twin


def _reversal_asymmetry(w: np.ndarray, twin: np.ndarray, samples: int = 20_000) -> float:
    """How much driving arcs backwards changes their cost, relative to their cost.

    Backwards means w[v, u], or w[tw v, tw u] with the twins swapped, whichever matches
    better: 0 for symmetric matrices and for Dubins coverage weights (a reversed path between
    reversed poses has the same length), large for ATSP-like instances. Estimated on a fixed
    sample of arcs, so the answer is deterministic.
    """
    n = w.shape[0]
    rng = np.random.default_rng(12345)
    u = rng.integers(0, n, samples)
    v = rng.integers(0, n, samples)
    fwd = w[u, v]
    scale = 0.0
    best = np.inf
    for back in (w[v, u], w[twin[v], twin[u]]):
        ok = (u != v) & np.isfinite(fwd) & np.isfinite(back)
        if ok.any():
            scale = max(scale, float(np.mean(np.abs(fwd[ok]))))
            best = min(best, float(np.mean(np.abs(fwd[ok] - back[ok]))))
    return best / scale if scale > 0 and np.isfinite(best) else 0.0


def _neighbour_lists(dist: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The k nearest successor (row 0) and predecessor (row 1) clusters of every cluster,
    nearest first, and their contracted distances."""
    nb = np.empty((2, dist.shape[0], k), dtype=np.int64)
    nbd = np.empty((2, dist.shape[0], k))
    for side, d in enumerate((dist, np.ascontiguousarray(dist.T))):
        nb[side], nbd[side] = nearest_per_row(d, k)
    return nb, nbd


def _enumerate(
    w: np.ndarray, cstart: np.ndarray, cmem: np.ndarray, m: int
) -> tuple[np.ndarray, float]:
    """Every cluster order (cluster 0 first), each with its optimal vertices: a proof."""
    n = len(cmem)
    pos = np.empty(m, np.int64)
    dist = np.empty(n)
    parent = np.empty(n, np.int64)
    out = np.empty(m, np.int64)
    best_cost, best = np.inf, out.copy()
    for rest in itertools.permutations(range(1, m)):
        order = np.array((0, *rest), dtype=np.int64)
        pos[order] = np.arange(m)
        cost = cluster_opt(w, cstart, cmem, order, pos, 0, dist, parent, out)
        if cost < best_cost:
            best_cost, best = cost, out.copy()
    return best, float(best_cost)
