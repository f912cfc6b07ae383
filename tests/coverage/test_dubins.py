"""Dubins kernel against an independent oracle, OMPL's numbers, path continuity and edge cases.

The oracle shares no formula with the kernel. It works in the world frame: for each word it
sweeps the first arc's angle t over a fine grid, finds every t at which the rest of the word
closes (CSC: the straight from the first arc is tangent to the end circle with the right
orientation; CCC: the middle circle touches the end circle), refines each bracket by
bisection and reads p and q off the geometry. Both CCC solutions are kept, so the oracle also
checks that the kernel's "middle arc longer than pi" rule loses nothing.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from mission_planner.coverage.dubins import (
    WORDS,
    dubins_length_matrix,
    dubins_lengths,
    dubins_path,
    dubins_paths,
    dubins_rows,
)
from mission_planner.coverage.segment_rows import (
    row_end,
    rows_length,
    segment_rows,
    segments_from_rows,
)
from mission_planner.coverage.types import COVERAGE, TRANSIT, Arc, Pose, Straight
from mission_planner.errors import InvalidOption

TWO_PI = 2.0 * math.pi
DUBINS_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "gtsplib" / "dubins"


# ---------------------------------------------------------------------------------------------
# The oracle
# ---------------------------------------------------------------------------------------------

# word -> (first turn, middle turn or 0 for a straight, last turn); +1 left, -1 right
TURNS = {w: tuple({"L": 1, "S": 0, "R": -1}[c] for c in w) for w in WORDS}


def _wrap(x: np.ndarray) -> np.ndarray:
    """To [0, 2*pi), with no snapping: a sweep of 2*pi - 1e-12 is a full loop here."""
    return np.mod(x, TWO_PI)


def _centre(pose: np.ndarray, turn: int, r: float) -> tuple[np.ndarray, np.ndarray]:
    x, y, h = pose[..., 0], pose[..., 1], pose[..., 2]
    return x - turn * r * np.sin(h), y + turn * r * np.cos(h)


def _closure(word: str, t: np.ndarray, s: np.ndarray, e: np.ndarray, r: float):
    """For first-arc angles ``t`` (broadcast against the pose rows): the closure residual f
    (zero where the word closes) and the word's p, q there, with a validity mask."""
    s1, s2, s3 = TURNS[word]
    c0x, c0y = _centre(s, s1, r)
    c1x, c1y = _centre(e, s3, r)
    c0x, c0y, c1x, c1y = (v[:, None] for v in (c0x, c0y, c1x, c1y))
    psi = s[:, 2:3] + s1 * t  # heading after the first arc
    sin_psi, cos_psi = np.sin(psi), np.cos(psi)
    px, py = c0x + s1 * r * sin_psi, c0y - s1 * r * cos_psi  # position after the first arc
    h1 = e[:, 2:3]
    if s2 == 0:
        # line through P with heading psi; the end circle's centre must sit s3 * r to its left
        ux, uy = c1x - px, c1y - py
        f = (-sin_psi * ux + cos_psi * uy) - s3 * r
        p = (cos_psi * ux + sin_psi * uy) / r
        q = _wrap(s3 * (h1 - psi))
        return f, p, q, p >= -1e-9
    # middle circle (turn s2) tangent at P; it must touch the end circle (centres 2r apart)
    mx, my = px - s2 * r * sin_psi, py + s2 * r * cos_psi
    f = (mx - c1x) ** 2 + (my - c1y) ** 2 - 4.0 * r * r
    jx, jy = 0.5 * (mx + c1x) - mx, 0.5 * (my + c1y) - my  # junction relative to the middle centre
    psi2 = np.arctan2(s2 * jx, -s2 * jy)  # heading there, on the middle circle
    p = _wrap(s2 * (psi2 - psi))
    q = _wrap(s3 * (h1 - psi2))
    return f, p, q, np.ones_like(f, dtype=bool)


def oracle(
    starts: np.ndarray, ends: np.ndarray, r: float, grid: int = 720, chunk: int = 500
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shortest closing word by scan + bisection: (lengths, word index, (t, p, q) unit lengths)."""
    n = len(starts)
    best = np.full(n, np.inf)
    best_word = np.full(n, -1)
    best_tpq = np.zeros((n, 3))
    ts = np.linspace(0.0, TWO_PI, grid + 1)[None, :]
    for i0 in range(0, n, chunk):
        s, e = starts[i0 : i0 + chunk], ends[i0 : i0 + chunk]
        for w, word in enumerate(WORDS):
            f = _closure(word, ts, s, e, r)[0]
            rows, cols = np.nonzero((f[:, :-1] <= 0.0) != (f[:, 1:] <= 0.0))
            if len(rows) == 0:
                continue
            lo, hi = ts[0, cols], ts[0, cols + 1]
            f_lo = f[rows, cols]
            ss, ee = s[rows], e[rows]
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                f_mid = _closure(word, mid[:, None], ss, ee, r)[0][:, 0]
                same = (f_mid <= 0.0) == (f_lo <= 0.0)
                lo, f_lo = np.where(same, mid, lo), np.where(same, f_mid, f_lo)
                hi = np.where(same, hi, mid)
            t = _wrap(0.5 * (lo + hi))
            _, p, q, ok = (v[:, 0] for v in _closure(word, t[:, None], ss, ee, r))
            total = np.where(ok, r * (t + np.maximum(p, 0.0) + q), np.inf)
            order = np.lexsort((total, rows))  # by row, shortest root first
            first = order[np.unique(rows[order], return_index=True)[1]]
            row = i0 + rows[first]
            better = total[first] < best[row]
            row, first = row[better], first[better]
            best[row], best_word[row] = total[first], w
            best_tpq[row] = np.column_stack([t[first], np.maximum(p[first], 0.0), q[first]])
    return best, best_word, best_tpq


def random_pairs(n: int, seed: int, spread: float) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    starts = np.column_stack([rng.uniform(-spread, spread, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    ends = np.column_stack([rng.uniform(-spread, spread, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    return starts, ends


def compose(start: Pose, word: str, tpq: tuple[float, float, float], r: float) -> Pose:
    """End pose of a word driven with the types.py primitives."""
    pose = start
    for turn, length in zip(TURNS[word], tpq, strict=True):
        seg = Straight(pose, length * r) if turn == 0 else Arc(pose, r, turn, length)
        pose = seg.end
    return pose


def heading_gap(a: float, b: float) -> float:
    return abs(math.remainder(a - b, TWO_PI))


# ---------------------------------------------------------------------------------------------
# 1. Analytic lengths equal the oracle's shortest closing word (10,000 seeded pairs)
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def oracle_case() -> dict[str, np.ndarray]:
    r = 1.7
    # 6,000 pairs within a few radii (all six words in play, CCC words included) + 4,000 far
    near_s, near_e = random_pairs(6000, seed=11, spread=2.5 * r)
    far_s, far_e = random_pairs(4000, seed=12, spread=15.0 * r)
    starts, ends = np.vstack([near_s, far_s]), np.vstack([near_e, far_e])
    lengths, words, tpq = oracle(starts, ends, r)
    return {"r": r, "starts": starts, "ends": ends, "oracle": lengths, "words": words, "tpq": tpq}


def test_oracle_closes_its_own_paths(oracle_case):
    """The oracle's answers, driven with Arc/Straight from types.py, reach the end pose."""
    r, starts, ends = oracle_case["r"], oracle_case["starts"], oracle_case["ends"]
    assert np.all(oracle_case["words"] >= 0)  # every pair has some closing word
    for i in range(0, len(starts), 25):  # 400 of them
        word = WORDS[oracle_case["words"][i]]
        end = compose(Pose(*starts[i]), word, tuple(oracle_case["tpq"][i]), r)
        assert math.hypot(end.x_m - ends[i, 0], end.y_m - ends[i, 1]) < 1e-7
        assert heading_gap(end.heading_rad, ends[i, 2]) < 1e-7


def test_lengths_match_oracle_on_10k_pairs(oracle_case):
    r = oracle_case["r"]
    got = dubins_lengths(oracle_case["starts"], oracle_case["ends"], r)
    want = oracle_case["oracle"]
    assert got.shape == (10_000,)
    assert np.all(got <= want + 1e-8)  # never longer than a path the oracle found
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-7)
    # the near half really exercises every word as the winner
    assert set(oracle_case["words"][:6000]) == set(range(6))


def test_every_word_of_dubins_paths_closes_on_10k_pairs(oracle_case):
    """Forward check of the kernel's own (t, p, q): each feasible word lands on the end pose.

    dubins_paths builds its segments by chaining the types.py primitives; here 2,000 pairs
    cover every word (the oracle test above already pins down the shortest for all 10,000).
    """
    r, starts, ends = oracle_case["r"], oracle_case["starts"], oracle_case["ends"]
    for i in range(0, len(starts), 5):
        target = Pose(*ends[i])
        for _, segs in dubins_paths(Pose(*starts[i]), target, r):
            end = segs[-1].end
            assert math.hypot(end.x_m - target.x_m, end.y_m - target.y_m) < 1e-9
            assert heading_gap(end.heading_rad, target.heading_rad) < 1e-9


def test_symmetries_on_10k_pairs(oracle_case):
    """Reversal (drive the path backwards with flipped headings), mirror, rigid motion, scale."""
    r, s, e = oracle_case["r"], oracle_case["starts"], oracle_case["ends"]
    base = dubins_lengths(s, e, r)
    flip = np.array([0.0, 0.0, math.pi])
    np.testing.assert_allclose(dubins_lengths(e + flip, s + flip, r), base, atol=1e-9)
    mirror = np.array([1.0, -1.0, -1.0])
    np.testing.assert_allclose(dubins_lengths(s * mirror, e * mirror, r), base, atol=1e-9)
    ang, shift = 0.7, np.array([1234.5, -987.25])
    rot = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])

    def move(p: np.ndarray) -> np.ndarray:
        return np.column_stack([p[:, :2] @ rot.T + shift, p[:, 2] + ang + 4 * TWO_PI])

    np.testing.assert_allclose(dubins_lengths(move(s), move(e), r), base, atol=1e-8)
    scale = np.array([3.0, 3.0, 1.0])
    np.testing.assert_allclose(dubins_lengths(s * scale, e * scale, 3 * r), 3 * base, atol=1e-8)


# ---------------------------------------------------------------------------------------------
# 2. OMPL reference weights in ../shared/gtsplib/dubins
# ---------------------------------------------------------------------------------------------

INSTANCES = sorted(DUBINS_DATA.glob("*.gtsp")) if DUBINS_DATA.is_dir() else []
NO_DATA = pytest.mark.skip(reason=f"{DUBINS_DATA} is absent (needs the shared data folder)")


def read_gtsp_matrix(path: Path) -> np.ndarray:
    lines = path.read_text().splitlines()
    header = dict(line.split(" : ", 1) for line in lines if " : " in line)
    n = int(header["DIMENSION"])
    start = lines.index("EDGE_WEIGHT_SECTION") + 1
    values = " ".join(lines[start : lines.index("GTSP_SET_SECTION")]).split()
    return np.array(values, dtype=np.int64).reshape(n, n)


def pass_poses(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(entries, exits), vertex order 0-based: 2i = pass i driven up (+y), 2i+1 = down."""
    x, y_bottom, y_top = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2).T
    up, down = np.full_like(x, math.pi / 2), np.full_like(x, -math.pi / 2)
    entries = np.empty((2 * len(x), 3))
    exits = np.empty((2 * len(x), 3))
    entries[0::2] = np.column_stack([x, y_bottom, up])
    exits[0::2] = np.column_stack([x, y_top, up])
    entries[1::2] = np.column_stack([x, y_top, down])
    exits[1::2] = np.column_stack([x, y_bottom, down])
    return entries, exits


@pytest.mark.parametrize(
    "gtsp", INSTANCES or [pytest.param(None, marks=NO_DATA)], ids=lambda p: getattr(p, "stem", "")
)
def test_matches_ompl_weights(gtsp):
    weights = read_gtsp_matrix(gtsp)
    entries, exits = pass_poses(gtsp.with_suffix(".passes.csv"))
    assert weights.shape == (len(entries), len(entries))
    same_pass = np.kron(np.eye(len(entries) // 2, dtype=bool), np.ones((2, 2), dtype=bool))
    # convention: the 2x2 block of a pass (its two directions) is 0, everything else is a length
    assert np.all(weights[same_pass] == 0)
    ours = 1000.0 * dubins_length_matrix(exits, entries, 2.5)
    err = np.abs(ours - weights)[~same_pass]
    # 0.5 from the rounding, plus a little because passes.csv keeps 6 decimals of the
    # coordinates OMPL saw (5e-7 m each, i.e. up to ~0.002 in units of 1/1000 m)
    assert err.max() <= 0.51, f"worst |1000 L - weight| = {err.max():.4f}"
    assert np.mean(np.round(ours[~same_pass]) == weights[~same_pass]) > 0.99


# ---------------------------------------------------------------------------------------------
# 3. Paths are continuous, curvature-bounded and as long as dubins_lengths says
# ---------------------------------------------------------------------------------------------


def check_path(segs, start: Pose, end: Pose, r: float, kind) -> float:
    assert segs, "a path between different poses has segments"
    first = segs[0].start
    assert math.hypot(first.x_m - start.x_m, first.y_m - start.y_m) < 1e-12
    assert heading_gap(first.heading_rad, start.heading_rad) < 1e-12
    for a, b in itertools.pairwise(segs):
        j = a.end
        assert math.hypot(j.x_m - b.start.x_m, j.y_m - b.start.y_m) < 1e-9
        assert heading_gap(j.heading_rad, b.start.heading_rad) < 1e-9
    for seg in segs:
        assert seg.kind == kind
        assert seg.length_m > 0
        if isinstance(seg, Arc):
            assert seg.radius_m == r  # curvature exactly 1 / r, never more
            assert seg.angle_rad < TWO_PI
    last = segs[-1].end
    assert math.hypot(last.x_m - end.x_m, last.y_m - end.y_m) < 1e-6
    assert heading_gap(last.heading_rad, end.heading_rad) < 1e-9
    return sum(seg.length_m for seg in segs)


@pytest.mark.parametrize("r", [0.3, 2.5, 40.0])
def test_paths_continuous_and_lengths_agree(r):
    starts, ends = random_pairs(400, seed=int(10 * r), spread=6 * r)
    lengths = dubins_lengths(starts, ends, r)
    kinds = [TRANSIT, COVERAGE]
    for i in range(len(starts)):
        start, end = Pose(*starts[i]), Pose(*ends[i])
        kind = kinds[i % 2]
        alternatives = dubins_paths(start, end, r, kind)
        assert 4 <= len(alternatives) <= 6  # LSL and RSR always exist; CSC inner ones mostly
        assert [a[0] for a in alternatives] == sorted(a[0] for a in alternatives)
        for length, segs in alternatives:
            assert check_path(segs, start, end, r, kind) == pytest.approx(length, abs=1e-9)
        best = dubins_path(start, end, r, kind)
        assert check_path(best, start, end, r, kind) == pytest.approx(lengths[i], abs=1e-9)
        assert alternatives[0][0] == pytest.approx(lengths[i], abs=1e-12)


def test_matrix_equals_pairwise_lengths():
    rng = np.random.default_rng(5)
    for m, k in [(37, 53), (70, 1500)]:  # one block of rows; several, on threads
        exits = np.column_stack([rng.uniform(-30, 30, (m, 2)), rng.uniform(-7, 7, m)])
        entries = np.column_stack([rng.uniform(-30, 30, (k, 2)), rng.uniform(-7, 7, k)])
        rows, cols = np.meshgrid(np.arange(m), np.arange(k), indexing="ij")
        for r in (0.0, 4.0):
            want = dubins_lengths(exits[rows.ravel()], entries[cols.ravel()], r).reshape(m, k)
            for workers in (None, 1, 3):
                got = dubins_length_matrix(exits, entries, r, workers=workers)
                assert got.shape == (m, k) and got.dtype == np.float64
                np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    assert dubins_length_matrix(exits[:0], entries, 4.0).shape == (0, k)
    assert dubins_length_matrix(exits, entries[:0], 4.0).shape == (m, 0)
    assert dubins_lengths(exits[:0], exits[:0], 4.0).shape == (0,)


# ---------------------------------------------------------------------------------------------
# 4. Edge cases
# ---------------------------------------------------------------------------------------------


def random_rigid_motions(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield rng.uniform(-1e4, 1e4, 2), rng.uniform(-np.pi, np.pi), rng.uniform(0.1, 50.0)


def place(local: tuple[float, float, float], shift, ang: float, r: float) -> Pose:
    """A pose given in unit-radius local coordinates, scaled by r, rotated by ang, shifted."""
    x, y, h = local[0] * r, local[1] * r, local[2]
    c, s = math.cos(ang), math.sin(ang)
    return Pose(shift[0] + c * x - s * y, shift[1] + s * x + c * y, h + ang)


def length(a: Pose, b: Pose, r: float) -> float:
    return float(dubins_lengths(a.as_array()[None], b.as_array()[None], r)[0])


def test_identical_poses_have_length_zero():
    for shift, ang, r in random_rigid_motions(200, seed=1):
        p = place((0.0, 0.0, 0.0), shift, ang, r)
        assert length(p, p, r) == pytest.approx(0.0, abs=1e-9)
        assert dubins_path(p, p, r) == ()
        q = Pose(p.x_m, p.y_m, p.heading_rad + 6 * math.pi)  # same pose, heading unnormalised
        assert length(p, q, r) == pytest.approx(0.0, abs=1e-9)


def test_about_turn_on_the_spot_is_7pi_over_3():
    """Same point, opposite heading: the classic LRL/RLR answer (1/3 + 5/3 + 1/3) * pi * r."""
    for shift, ang, r in random_rigid_motions(200, seed=2):
        a, b = place((0.0, 0.0, 0.0), shift, ang, r), place((0.0, 0.0, math.pi), shift, ang, r)
        assert length(a, b, r) == pytest.approx(7 * math.pi / 3 * r, rel=1e-9)
        check_path(dubins_path(a, b, r), a, b, r, TRANSIT)


def test_straight_ahead_is_one_straight_without_spurious_loops():
    for shift, ang, r in random_rigid_motions(300, seed=3):
        dist = float(np.random.default_rng(int(r * 1e6)).uniform(1e-3, 1e3))
        a, b = place((0.0, 0.0, 0.0), shift, ang, r), place((dist, 0.0, 0.0), shift, ang, r)
        assert length(a, b, r) == pytest.approx(dist * r, rel=1e-9, abs=1e-9)
        segs = dubins_path(a, b, r)
        assert len(segs) == 1 and isinstance(segs[0], Straight)


def test_tangent_circles_lsr_boundary():
    """(1, 1, pi/2) is a quarter left arc from (0, 0, 0): the LSR circles touch (p = 0) and
    the LSL circles coincide, so rounding decides feasibility unless the kernel allows for it."""
    for shift, ang, r in random_rigid_motions(300, seed=4):
        a, b = place((0.0, 0.0, 0.0), shift, ang, r), place((1.0, 1.0, math.pi / 2), shift, ang, r)
        assert length(a, b, r) == pytest.approx(math.pi / 2 * r, rel=1e-8)
        segs = dubins_path(a, b, r)
        assert len(segs) == 1 and isinstance(segs[0], Arc) and segs[0].turn == 1
        check_path(segs, a, b, r, TRANSIT)


def test_ccc_at_its_distance_limit():
    """End circles exactly 4 r apart (acos argument 1 up to rounding): all six words exist."""
    for shift, ang, r in random_rigid_motions(300, seed=5):
        a, b = place((0.0, 0.0, 0.0), shift, ang, r), place((4.0, 0.0, 0.0), shift, ang, r)
        alternatives = dubins_paths(a, b, r)
        assert len(alternatives) == 6
        assert alternatives[0][0] == pytest.approx(4 * r, rel=1e-9)
        for _, segs in alternatives:
            check_path(segs, a, b, r, TRANSIT)


BOUNDARY_ENDS = np.array(
    [
        [1.0, 1.0, math.pi / 2],  # quarter arc: LSR circles touch, LSL circles coincide
        [4.0, 0.0, 0.0],  # CCC centres exactly 4 apart
        [0.0, 0.0, math.pi],  # about-turn on the spot
        [2.0, 0.0, 0.0],  # straight ahead
        [0.0, 0.0, 0.0],  # identical
    ]
)


def boundary_pairs(low: float, high: float, reps: int, seed: int):
    rng = np.random.default_rng(seed)
    n = len(BOUNDARY_ENDS) * reps
    eps = 10.0 ** rng.uniform(low, high, (n, 3)) * rng.choice([-1, 1], (n, 3))
    return np.zeros((n, 3)), np.repeat(BOUNDARY_ENDS, reps, axis=0) + eps


def test_near_word_boundaries_match_oracle():
    """Poses nudged by 1e-7..1e-3 off the boundary configurations: exact answers required."""
    starts, ends = boundary_pairs(-7, -3, reps=150, seed=6)
    got = dubins_lengths(starts, ends, 1.0)
    want = oracle(starts, ends, 1.0, grid=2000)[0]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)


def test_inside_the_rounding_band_near_misses_beat_loops():
    """Nudged by 1e-15..1e-10, i.e. rounding noise: the kernel may take the boundary as exact,
    so it is never longer than a path that truly closes, never NaN, and its built path still
    lands on the target to within 1e-4 r instead of adding a 2*pi*r loop."""
    starts, ends = boundary_pairs(-15, -10, reps=100, seed=9)
    got = dubins_lengths(starts, ends, 1.0)
    want = oracle(starts, ends, 1.0, grid=2000)[0]
    assert np.all(np.isfinite(got)) and np.all(got <= want + 1e-6)
    limits = dubins_lengths(np.zeros((len(BOUNDARY_ENDS), 3)), BOUNDARY_ENDS, 1.0)
    np.testing.assert_allclose(got, np.repeat(limits, 100), atol=1e-6)  # no jumps
    np.testing.assert_allclose(limits, [math.pi / 2, 4.0, 7 * math.pi / 3, 2.0, 0.0], atol=1e-12)
    for i in range(0, len(starts), 7):
        a, b = Pose(*starts[i]), Pose(*ends[i])
        segs = dubins_path(a, b, 1.0)
        end = segs[-1].end if segs else a
        assert math.hypot(end.x_m - b.x_m, end.y_m - b.y_m) < 1e-4
        assert heading_gap(end.heading_rad, b.heading_rad) < 1e-4


def test_radius_zero_is_euclidean():
    starts, ends = random_pairs(1000, seed=7, spread=50.0)
    want = np.hypot(*(ends[:, :2] - starts[:, :2]).T)
    np.testing.assert_array_equal(dubins_lengths(starts, ends, 0.0), want)
    a, b = Pose(*starts[0]), Pose(*ends[0])
    segs = dubins_path(a, b, 0.0, COVERAGE)
    assert len(segs) == 1 and isinstance(segs[0], Straight) and segs[0].kind == COVERAGE
    assert segs[0].length_m == pytest.approx(want[0])
    assert math.hypot(segs[0].end.x_m - b.x_m, segs[0].end.y_m - b.y_m) < 1e-9
    assert dubins_path(a, Pose(a.x_m, a.y_m, 1.0), 0.0) == ()


def test_radius_much_larger_than_distance():
    r = 1e4
    starts, ends = random_pairs(300, seed=8, spread=10.0)
    got = dubins_lengths(starts, ends, r)
    want = oracle(starts, ends, r, grid=2000)[0]
    assert np.all(np.isfinite(got)) and np.all(got >= np.hypot(*(ends - starts)[:, :2].T))
    np.testing.assert_allclose(got, want, rtol=1e-8)
    # a 10 cm sidestep over 100 m with a 10 km radius is an S-bend barely longer than 100 m,
    # but over 10 m it cannot be done without a loop (an S-bend needs sqrt(4 r 0.1) = 63 m)
    assert 100.0 < length(Pose(0.0, 0.0, 0.0), Pose(100.0, 0.1, 0.0), r) < 100.0 + 1e-3
    assert length(Pose(0.0, 0.0, 0.0), Pose(10.0, 0.1, 0.0), r) > TWO_PI * r
    for i in range(0, 300, 10):
        a, b = Pose(*starts[i]), Pose(*ends[i])
        check_path(dubins_path(a, b, r), a, b, r, TRANSIT)


@pytest.mark.parametrize("bad", [-1.0, -1e-9, float("nan"), float("inf")])
def test_bad_radius_is_invalid_option(bad):
    pose = np.zeros((1, 3))
    with pytest.raises(InvalidOption, match="radius") as info:
        dubins_lengths(pose, pose, bad)
    assert repr(bad) in str(info.value)
    with pytest.raises(InvalidOption, match="radius"):
        dubins_length_matrix(pose, pose, bad)
    with pytest.raises(InvalidOption, match="radius"):
        dubins_path(Pose(0, 0, 0), Pose(1, 0, 0), bad)


def test_bad_shapes_and_options():
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        dubins_lengths(np.zeros((2, 2)), np.zeros((2, 2)), 1.0)
    with pytest.raises(ValueError, match="same shape"):
        dubins_lengths(np.zeros((2, 3)), np.zeros((3, 3)), 1.0)
    with pytest.raises(InvalidOption, match="workers"):
        dubins_length_matrix(np.zeros((2, 3)), np.zeros((2, 3)), 1.0, workers=0)


def test_rows_of_the_shortest_word_are_the_path_dubins_path_builds():
    rng = np.random.default_rng(8)
    for _ in range(500):
        a, b = rng.uniform([-80, -80, -4], [80, 80, 4], (2, 3))
        segments = dubins_path(Pose(*a), Pose(*b), 7.0)
        rows = dubins_rows(a, b, 7.0)
        assert rows_length(rows) == pytest.approx(sum(s.length_m for s in segments), abs=1e-9)
        end = row_end(rows[-1]) if len(rows) else a
        assert math.hypot(end[0] - b[0], end[1] - b[1]) < 1e-6
        # rows and segments convert into each other
        np.testing.assert_allclose(segment_rows(segments_from_rows(rows, TRANSIT)), rows)
