"""Several vehicles: the exact tour k-split, route and area clustering, executors, separation."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPoint

from mission_planner.coverage.decomposition import decompose
from mission_planner.coverage.graph import build_problem, steps_from_tour
from mission_planner.coverage.multi import (
    MultiPlan,
    ProcessExecutor,
    SerialExecutor,
    area_clustering,
    group_estimates,
    min_max_partition,
    min_separation,
    partition_passes,
    plan_vehicles,
    positions_along,
    route_clustering,
    split_tour,
    stagger_delays,
)
from mission_planner.coverage.multi.routes import (
    best_directions,
    directions_along,
    dubins_legs,
    legs_from_weights,
)
from mission_planner.coverage.multi.split import split_legs
from mission_planner.coverage.passes import make_passes
from mission_planner.coverage.reductions import reduce
from mission_planner.coverage.solvers import solve
from mission_planner.coverage.tour import tour_to_path
from mission_planner.coverage.types import Arc, Pass, Path, Pose, Straight, Tour, TourStep
from mission_planner.coverage.verify import coverage_fraction
from mission_planner.errors import InvalidOption
from mission_planner.geo import load_area
from mission_planner.testing.checks import check_path, check_path_drives_passes
from tests.conftest import GEODATA

RADIUS = 15.0
SERIAL = SerialExecutor()


def _field(n: int, spacing: float = 30.0, length: float = 300.0) -> list[Pass]:
    """Parallel passes of uneven length, as a boustrophedon lake would give."""
    return [
        Pass(
            i,
            0,
            (i * spacing, 10.0 * math.cos(i)),
            (i * spacing, length + 40.0 * math.sin(i)),
            30.0,
        )
        for i in range(n)
    ]


def _single(passes: list[Pass], start: tuple[float, float], limit: float = 1.0):
    problem = build_problem(passes, start, RADIUS)
    solution = solve(problem, "ortools", time_limit_s=limit)
    tour = Tour(Pose(*start, 0.0), steps_from_tour(solution.tour), solution.cost)
    return problem, tour, tour_to_path(tour, passes, RADIUS)


def _check_multi(result: MultiPlan, passes: list[Pass], start: tuple[float, float]) -> None:
    seen = sorted(i for v in result.vehicles for i in v.pass_indices)
    assert seen == list(range(len(passes))), "every pass exactly once across the fleet"
    assert len(result.vehicles) <= result.vehicles_requested
    for v in result.vehicles:
        assert v.tour.steps, "no vehicle is sent out with nothing to do"
        check_path(v.path, RADIUS)
        check_path_drives_passes(v.path, v.tour, passes)
        first, last = v.path.start, v.path.end
        assert (first.x_m, first.y_m) == pytest.approx(start)
        assert (last.x_m, last.y_m) == pytest.approx(start, abs=1e-6)
        assert v.transit_length_m == pytest.approx(v.tour.transit_length_m, rel=1e-9)
        assert v.total_length_m == pytest.approx(v.coverage_length_m + v.transit_length_m)
    assert result.makespan_m == pytest.approx(max(v.total_length_m for v in result.vehicles))
    assert result.makespan_m >= result.total_m / result.vehicles_requested - 1e-9


# ---- the exact k-split -------------------------------------------------------------------


def _brute_force_split(weights, order, coverage, k):
    """Every cut into <= k pieces, every direction of every pass: (least makespan, its total)."""
    n = len(order)

    def piece(ids):
        best = math.inf
        for dirs in itertools.product((0, 1), repeat=len(ids)):
            v = [1 + 2 * p + d for p, d in zip(ids, dirs, strict=True)]
            t = weights[0, v[0]] + weights[v[-1], 0]
            t += sum(weights[a, b] for a, b in itertools.pairwise(v))
            best = min(best, t)
        return best + sum(coverage[p] for p in ids)

    cost = {(i, j): piece(order[i:j]) for i in range(n) for j in range(i + 1, n + 1)}
    found = []
    for parts in range(1, k + 1):
        for cuts in itertools.combinations(range(1, n), parts - 1):
            bounds = (0, *cuts, n)
            lengths = [cost[a, b] for a, b in itertools.pairwise(bounds)]
            found.append((max(lengths), sum(lengths)))
    makespan = min(m for m, _ in found)
    total = min(t for m, t in found if m <= makespan * (1 + 1e-12))
    return makespan, total


@pytest.mark.parametrize("k", [2, 3])
def test_split_is_optimal_over_all_cuts_and_directions(k):
    rng = np.random.default_rng(7)
    passes = [
        Pass(i, 0, tuple(rng.uniform(0, 300, 2)), tuple(rng.uniform(0, 300, 2)), 30.0)
        for i in range(7)
    ]
    start = (-40.0, 20.0)
    weights = build_problem(passes, start, RADIUS).weights
    order = [int(p) for p in rng.permutation(7)]  # any tour, not a good one
    coverage = np.array([p.length_m for p in passes])
    split = split_tour(weights, order, coverage, k)
    makespan, total = _brute_force_split(weights, order, coverage, k)
    assert split.makespan_m == pytest.approx(makespan, rel=1e-12)
    assert sum(split.lengths_m) == pytest.approx(total, rel=1e-12)
    assert [p for piece in split.pieces for p in piece] == order, "pieces are consecutive"
    # the reported lengths are what the vehicles really drive
    for piece, rev, length in zip(split.pieces, split.reverse, split.lengths_m, strict=True):
        steps = tuple(TourStep(p, r) for p, r in zip(piece, rev, strict=True))
        path = tour_to_path(Tour(Pose(*start, 0.0), steps, 0.0), passes, RADIUS)
        assert path.length_m == pytest.approx(length, rel=1e-9)


def test_min_max_partition_handles_costs_that_do_not_grow_with_the_run():
    rng = np.random.default_rng(3)
    n, k = 8, 3
    cost = rng.uniform(1.0, 10.0, (n, n))  # cost[i, j] of run i..j: arbitrary, not monotone

    def columns():
        for j in range(n):
            yield cost[: j + 1, j].copy()

    runs, longest = min_max_partition(columns, n, k)
    best = math.inf
    for parts in range(1, k + 1):
        for cuts in itertools.combinations(range(1, n), parts - 1):
            bounds = (0, *cuts, n)
            best = min(best, max(cost[a, b - 1] for a, b in itertools.pairwise(bounds)))
    assert longest == pytest.approx(best)
    assert runs[0][0] == 0 and runs[-1][1] == n and len(runs) <= k
    assert all(a[1] == b[0] for a, b in itertools.pairwise(runs))
    assert max(cost[a, b - 1] for a, b in runs) == pytest.approx(best)


def test_best_directions_beat_every_other_assignment():
    rng = np.random.default_rng(11)
    passes = [
        Pass(i, 0, tuple(rng.uniform(0, 200, 2)), tuple(rng.uniform(0, 200, 2)), 20.0)
        for i in range(6)
    ]
    weights = build_problem(passes, (0.0, 0.0), RADIUS).weights
    order = [3, 0, 5, 1, 4, 2]
    down, transit = best_directions(weights, order)
    brute = min(
        weights[0, 1 + 2 * order[0] + d[0]]
        + sum(
            weights[1 + 2 * a + da, 1 + 2 * b + db]
            for (a, da), (b, db) in itertools.pairwise(zip(order, d, strict=True))
        )
        + weights[1 + 2 * order[-1] + d[-1], 0]
        for d in itertools.product((0, 1), repeat=6)
    )
    assert transit == pytest.approx(brute)
    v = [1 + 2 * p + int(r) for p, r in zip(order, down, strict=True)]
    again = (
        weights[0, v[0]] + sum(weights[a, b] for a, b in itertools.pairwise(v)) + weights[v[-1], 0]
    )
    assert again == pytest.approx(transit)


# ---- route clustering --------------------------------------------------------------------


def test_route_clustering_one_vehicle_is_the_single_tour():
    passes = _field(10)
    start = (-40.0, -50.0)
    problem, tour, path = _single(passes, start)
    result = route_clustering(passes, start, RADIUS, 1, problem=problem, tour=tour, executor=SERIAL)
    _check_multi(result, passes, start)
    assert len(result.vehicles) == 1
    assert result.makespan_m == pytest.approx(path.length_m, rel=1e-9)
    assert result.base_tour_length_m == pytest.approx(path.length_m, rel=1e-9)


def test_route_clustering_makespan_falls_with_more_vehicles():
    passes = _field(16)
    start = (-40.0, -50.0)
    problem, tour, path = _single(passes, start)
    spans = []
    for k in range(1, 6):
        result = route_clustering(
            passes,
            start,
            RADIUS,
            k,
            problem=problem,
            tour=tour,
            iterations=30,
            executor=SERIAL,
        )
        _check_multi(result, passes, start)
        spans.append(result.makespan_m)
    assert all(b <= a + 1e-9 for a, b in itertools.pairwise(spans)), spans
    assert spans[-1] < 0.5 * spans[0], "five boats should need well under half the time of one"
    # Frederickson-Hecht-Kim: the longest piece of a k-split is within L/k + the longest round
    # trip to a single pass
    weights = problem.weights
    trip = max(best_directions(weights, [i])[1] + passes[i].length_m for i in range(len(passes)))
    for k, span in enumerate(spans, start=1):
        assert span <= path.length_m / k + trip + 1e-6


def test_route_clustering_solves_its_own_tour_when_not_given_one():
    passes = _field(9)
    start = (150.0, -80.0)
    result = route_clustering(passes, start, RADIUS, 3, iterations=30, executor=SERIAL)
    _check_multi(result, passes, start)
    assert set(result.timings_s) >= {"solve", "split", "reoptimise", "path"}
    assert result.base_tour_length_m is not None
    assert result.makespan_m < result.base_tour_length_m
    assert result.solve_modes == ("dense", "dense")


def test_tour_legs_from_dubins_are_the_matrix_entries():
    rng = np.random.default_rng(5)
    passes = [
        Pass(i, 0, tuple(rng.uniform(0, 300, 2)), tuple(rng.uniform(0, 300, 2)), 30.0)
        for i in range(9)
    ]
    start = (-20.0, 40.0)
    order = [int(p) for p in rng.permutation(9)]
    weights = build_problem(passes, start, RADIUS).weights
    want, got = legs_from_weights(weights, order), dubins_legs(passes, order, start, RADIUS)
    for name in ("leave", "back", "step"):
        assert getattr(got, name) == pytest.approx(getattr(want, name), rel=1e-12), name
    coverage = np.array([p.length_m for p in passes])
    by_matrix = split_tour(weights, order, coverage, 3)
    by_legs = split_legs(got, order, coverage, 3)
    assert by_legs == by_matrix


def test_route_clustering_of_a_lake_above_the_dense_limit_solves_in_parts(monkeypatch):
    """Small dense_max_passes: the single tour and the big pieces go through the parts mode,
    and no GTSP bigger than the limit is ever built."""
    import mission_planner.coverage.partition as partition
    import mission_planner.coverage.solve_tour as solve_tour_module

    built: list[int] = []
    for module in (partition, solve_tour_module):
        real = module.build_problem

        def counting(passes, *args, _real=real, **kwargs):
            built.append(len(passes))
            return _real(passes, *args, **kwargs)

        monkeypatch.setattr(module, "build_problem", counting)
    _, passes, start = _sample_lake_passes(swath=60.0)
    limit = 12
    assert len(passes) > 3 * limit
    result = route_clustering(
        passes,
        start,
        RADIUS,
        2,
        solver="native",
        iterations=30,
        executor=SERIAL,
        dense_max_passes=limit,
    )
    _check_multi(result, passes, start)
    assert result.solve_modes[0] == "parts" and "parts" in result.solve_modes[1:]
    assert built and max(built) <= limit
    # the makespan is still a real k-split: no worse than the cut's FHK bound
    single = result.base_tour_length_m
    assert result.makespan_m <= single / 2 + max(
        directions_along(dubins_legs(passes, [i], start, RADIUS))[1] + p.length_m
        for i, p in enumerate(passes)
    )


def test_route_clustering_cuts_a_tour_of_a_reduced_graph():
    passes = _field(12)
    start = (-40.0, -50.0)
    problem = reduce(build_problem(passes, start, RADIUS), "alternating")
    solution = solve(problem, "ortools", iterations=30)
    tour = Tour(Pose(*start, 0.0), steps_from_tour(solution.tour), solution.cost)
    result = route_clustering(
        passes, start, RADIUS, 3, problem=problem, tour=tour, iterations=30, executor=SERIAL
    )
    _check_multi(result, passes, start)
    assert result.makespan_m < (solution.cost + sum(p.length_m for p in passes)) / 2


# ---- area clustering ---------------------------------------------------------------------


def _hull(passes: list[Pass], ids) -> shapely.Geometry:
    return MultiPoint([pt for i in ids for pt in (passes[i].a, passes[i].b)]).convex_hull


def _sample_lake_passes(swath: float = 60.0, sweep: float = 0.3):
    area = load_area(GEODATA / "sample_lake.geojson")
    passes = make_passes(decompose(area.simplified(swath / 10), sweep), swath)
    shore = shapely.get_coordinates(area.polygon.geoms[0].exterior)[0]
    return area, passes, (float(shore[0]), float(shore[1]))


@pytest.mark.parametrize("k", [2, 3, 4])
def test_area_clusters_of_a_lake_do_not_overlap(k):
    _, passes, start = _sample_lake_passes()
    groups = partition_passes(passes, start, RADIUS, k)
    assert len(groups) == k
    assert sorted(i for g in groups for i in g) == list(range(len(passes)))
    hulls = [_hull(passes, g) for g in groups]
    for a, b in itertools.combinations(hulls, 2):
        assert a.intersection(b).area <= 0.01 * min(a.area, b.area), "areas overlap"


def test_bearing_clusters_are_wedges_from_the_launch_point():
    _, passes, start = _sample_lake_passes()
    groups = partition_passes(passes, start, RADIUS, 3, ordering="bearing")
    mids = np.array([np.add(p.a, p.b) / 2 for p in passes]) - start
    bearing = np.arctan2(mids[:, 1], mids[:, 0])
    label = np.empty(len(passes), dtype=int)
    for k, g in enumerate(groups):
        label[list(g)] = k
    around = label[np.argsort(bearing)]  # once around the launch point
    changes = int(np.sum(around != np.roll(around, 1)))
    assert changes == len(groups), "a wedge is split: its bearings interleave with another's"


def test_area_clusters_are_balanced():
    passes = _field(30, spacing=30.0, length=400.0)
    start = (435.0, -30.0)  # middle of the south shore
    groups = partition_passes(passes, start, RADIUS, 3)
    estimates = group_estimates(passes, start, RADIUS, groups)
    assert max(estimates) <= 1.1 * min(estimates)
    # the estimate's least longest group beats equal numbers of passes per boat
    naive = [tuple(range(i, i + 10)) for i in (0, 10, 20)]
    assert max(estimates) <= max(group_estimates(passes, start, RADIUS, naive)) + 1e-6
    result = area_clustering(passes, start, RADIUS, 3, iterations=30, executor=SERIAL)
    _check_multi(result, passes, start)
    lengths = [v.total_length_m for v in result.vehicles]
    assert max(lengths) <= 1.2 * min(lengths)


def test_area_clustering_one_vehicle_is_one_tour_over_everything():
    passes = _field(10)
    start = (-40.0, -50.0)
    _, _, path = _single(passes, start)
    result = area_clustering(passes, start, RADIUS, 1, iterations=30, executor=SERIAL)
    _check_multi(result, passes, start)
    assert result.makespan_m == pytest.approx(path.length_m, rel=0.01)


def test_process_and_serial_executors_give_identical_plans():
    passes = _field(18)
    start = (255.0, -40.0)
    kwargs = {"time_limit_s": 0.9, "seed": 5}
    serial = area_clustering(passes, start, RADIUS, 3, executor=SERIAL, **kwargs)
    with ProcessExecutor(max_workers=2) as pool:
        parallel = area_clustering(passes, start, RADIUS, 3, executor=pool, **kwargs)
        assert pool.map(abs, [-1, 2, -3]) == [1, 2, 3]
    assert [v.tour.steps for v in serial.vehicles] == [v.tour.steps for v in parallel.vehicles]
    assert serial.makespan_m == parallel.makespan_m


def test_every_vehicle_share_together_covers_a_lake():
    swath = 60.0
    area, passes, start = _sample_lake_passes(swath)
    for method in ("route", "area"):
        result = plan_vehicles(method, passes, start, RADIUS, 2, iterations=30, executor=SERIAL)
        _check_multi(result, passes, start)
        union = Path(tuple(s for v in result.vehicles for s in v.path.segments))
        covered, _ = coverage_fraction(area.polygon, union, swath)
        assert covered >= 0.995, method


def test_bad_requests_say_what_to_change():
    passes = _field(3)
    with pytest.raises(InvalidOption, match="--vehicles"):
        route_clustering(passes, (0.0, 0.0), RADIUS, 0, executor=SERIAL)
    with pytest.raises(InvalidOption, match="--clustering"):
        plan_vehicles("voronoi", passes, (0.0, 0.0), RADIUS, 2)
    with pytest.raises(InvalidOption, match="no passes"):
        area_clustering([], (0.0, 0.0), RADIUS, 2, executor=SERIAL)


def test_more_vehicles_than_passes_leaves_the_rest_at_home():
    passes = _field(3)
    start = (0.0, -40.0)
    for method in ("route", "area"):
        result = plan_vehicles(method, passes, start, RADIUS, 5, iterations=30, executor=SERIAL)
        _check_multi(result, passes, start)
        assert len(result.vehicles) <= 3


# ---- separation --------------------------------------------------------------------------


def _straight(x: float, y: float, heading: float, length: float) -> Path:
    return Path((Straight(Pose(x, y, heading), length),))


def test_min_separation_of_two_boats_passing_each_other():
    east = _straight(0.0, 0.0, 0.0, 20.0)  # (t, 0)
    west = _straight(20.0, 5.0, math.pi, 20.0)  # (20 - t, 5): closest at t = 10, 5 m apart
    sep = min_separation([east, west], speed_m_s=1.0, sample_dt_s=0.5)
    assert sep.min_distance_m == pytest.approx(5.0)
    assert sep.time_s == pytest.approx(10.0)
    assert sep.vehicles == (0, 1)


def test_a_finished_boat_waits_at_its_end():
    short = _straight(0.0, 0.0, 0.0, 10.0)  # done at t = 10, then sits at (10, 0)
    far = _straight(50.0, 50.0, 0.0, 1.0)
    south = _straight(10.0, 50.0, -math.pi / 2, 45.0)  # reaches (10, 5) at t = 45
    sep = min_separation([far, short, south], speed_m_s=1.0, sample_dt_s=1.0)
    assert sep.min_distance_m == pytest.approx(5.0)
    assert sep.time_s == pytest.approx(45.0)
    assert sep.vehicles == (1, 2)


def test_launch_area_can_be_left_out():
    east = _straight(0.0, 0.0, 0.0, 30.0)
    north = _straight(0.0, 0.0, math.pi / 2, 30.0)
    assert min_separation([east, north], 1.0, 0.5).min_distance_m == 0.0
    sep = min_separation([east, north], 1.0, 0.5, ignore_within_m=5.0)
    assert sep.min_distance_m == pytest.approx(5.0 * math.sqrt(2.0))
    assert sep.time_s == pytest.approx(5.0)
    late = min_separation([east, north], 1.0, 0.5, start_delays_s=[0.0, 8.0])
    assert late.min_distance_m == pytest.approx(0.0)  # north waits at the start until t = 8
    assert late.time_s == pytest.approx(0.0)


def _square_loop(side: float) -> Path:
    """From (0, 0) round a square, anticlockwise, and home (straights only)."""
    segs, pose = [], Pose(0.0, 0.0, 0.0)
    for _ in range(4):
        seg = Straight(pose, side)
        segs.append(seg)
        pose = Pose(seg.end.x_m, seg.end.y_m, seg.end.heading_rad + math.pi / 2)
    return Path(tuple(segs))


def test_a_staggered_start_separates_boats_on_the_same_loop():
    # Two boats on one route: together they are never apart; 300 s apart at 1 m/s they are a
    # side of the square apart, at least 300 / sqrt(2) m across a corner.
    loop = _square_loop(300.0)
    together = min_separation([loop, loop], 1.0, 1.0, ignore_within_m=50.0)
    assert together.min_distance_m == pytest.approx(0.0)
    delays = stagger_delays(2, 300.0)
    assert delays == [0.0, 300.0]
    apart = min_separation([loop, loop], 1.0, 1.0, ignore_within_m=50.0, start_delays_s=delays)
    assert apart.min_distance_m == pytest.approx(300.0 / math.sqrt(2.0), rel=1e-3)
    with pytest.raises(InvalidOption, match="--stagger-s"):
        stagger_delays(2, -1.0)
    with pytest.raises(InvalidOption, match="--stagger-s"):
        stagger_delays(2, math.nan)


def test_positions_follow_arcs_and_straights():
    arc = Arc(Pose(3.0, -2.0, 0.4), 12.0, -1, 2.5)
    line = Straight(arc.end, 17.0)
    path = Path((arc, line))
    s = np.linspace(0.0, path.length_m, 57)
    got = positions_along(path, s)
    want = np.array(
        [arc.pose_at(x)[:2] if x <= arc.length_m else line.pose_at(x - arc.length_m)[:2] for x in s]
    )
    assert got == pytest.approx(want, abs=1e-9)
    beyond = positions_along(path, np.array([path.length_m + 100.0]))[0]
    assert beyond == pytest.approx([path.end.x_m, path.end.y_m])
