"""The per-region sweep direction experiment of ``bench/dendritic.py`` (issue 16): not used by
the planner, because on every shared lake it gains nothing (see bench/results/dendritic.md).

Regions of a lake, each swept along its own direction (dendritic reservoirs).

One direction for a whole reservoir sweeps its long arms across: an arm 300 m wide and 2 km
long takes 33 short passes and 33 turns where 5 along it would do. Here the boustrophedon cells
at the global direction are cut into pieces about half a swath long; each piece is given the
direction best for the water within a few swaths of it; neighbouring pieces of one direction
join into regions, and regions merge while an estimate of the plan says merging is cheaper.
Each direction's regions are then decomposed at that direction, so their passes still cover
exactly what the region holds (the thesis's covering segments), and the regions together are
the lake. Verified coverage is computed on the lake, as for one direction.

The estimate needs no decomposition, so every piece and region is scored at every direction:
a region of area A, swept by passes along direction u with swath w, has about
T(u) / (2 w) + 0.35 C(u) passes and A / w + 0.55 P(u) + 0.25 w C(u) of pass length, where T(u)
is its boundary projected across u (each strip meets the boundary twice), P(u) the boundary
projected along u (a strip beside a shore is partly full) and C(u) the number of its vertices
where the boundary turns back across u (where cells start and end). The factors are least
squares fits to the real decomposition over 12 directions on Jocassee and Hartwell at 60 m
(pass counts within 1 %). All three are sums over edges and vertices, and the borders between
pieces are all straight and along the global passes, so merging two regions only takes their
shared border off. Each region also pays ``REGION_COST_TURNS`` turns (entering and leaving it).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.spatial import cKDTree
from shapely.geometry import MultiPolygon, Polygon

from mission_planner.coverage.decomposition import MonotoneCell, decompose, rotate_xy
from mission_planner.layout import cells_cost_estimate

__all__ = ["DIRECTION_STEP_DEG", "REGION_COST_TURNS", "directed_cells", "sweep_cost"]

#: Directions tried for every piece and region (degrees apart, over 180).
DIRECTION_STEP_DEG = 5.0
#: What a region costs by being one (the turns into and out of it), in neighbour turns.
REGION_COST_TURNS = 2.0
#: A piece's direction is that of the water within this many swaths of it.
WINDOW_SWATHS = 6.0
#: A piece keeps the global direction unless another is this much cheaper for its window.
KEEP_GLOBAL_SHARE = 0.05
_GRID_M = 1e-3  # pieces are joined on a millimetre grid
#: Regions smaller than this many square swaths join the neighbour they share most border with.
TINY_REGION_SWATHS2 = 16.0

_PHI = np.radians(np.arange(0.0, 180.0, DIRECTION_STEP_DEG))  # in the global frame
_GLOBAL_SLOT = int(np.argmin(np.abs(_PHI - math.pi / 2)))  # passes along +y: the global ones
_SIN, _COS = np.abs(np.sin(_PHI)), np.abs(np.cos(_PHI))


@dataclass(frozen=True)
class _Pieces:
    """Pieces of the global cells in the rotated frame: their polygons, area, shore edges
    projected along (``along``) and across (``across``) every direction, shore vertices turning
    back across it (``critical``), centroid, and both vertical sides (x, low, high)."""

    cell: np.ndarray
    first: np.ndarray
    last: np.ndarray
    polygons: list[Polygon]
    area: np.ndarray
    along: np.ndarray
    across: np.ndarray
    critical: np.ndarray
    centre: np.ndarray
    left: np.ndarray
    right: np.ndarray

    @property
    def side_length(self) -> np.ndarray:
        return (self.left[:, 2] - self.left[:, 1]) + (self.right[:, 2] - self.right[:, 1])


def sweep_cost(
    area: np.ndarray,
    along: np.ndarray,
    across: np.ndarray,
    critical: np.ndarray,
    swath_width_m: float,
    turn_m: float,
    per_row: bool = False,
) -> np.ndarray:
    """The estimate (metres) of sweeping each row at each direction (at one direction each
    with ``per_row``: then every argument has one value a row): pass length + turns."""
    w = swath_width_m
    cover = area if per_row else area[..., None]
    length = cover / w + 0.55 * along + 0.25 * w * critical
    passes = across / (2.0 * w) + 0.35 * critical
    return length + passes * turn_m


def directed_cells(
    outline: MultiPolygon | Polygon,
    swath_width_m: float,
    turn_m: float,
    global_angle_rad: float,
    *,
    fall_back: bool = True,
) -> tuple[list[MonotoneCell], int]:
    """Cells of ``outline`` in regions with their own pass directions (``sweep_angle_rad`` of
    each cell), and the number of regions; with ``fall_back``, the global decomposition itself
    where the regions' real strips cost no less.

    ``turn_m`` is the length of the turn from one pass into its neighbour.
    """
    base = decompose(outline, global_angle_rad)
    rotated = shapely.transform(outline, lambda xy: rotate_xy(xy, math.pi / 2 - global_angle_rad))
    pieces = _cut(base, rotated, 0.5 * swath_width_m)
    if len(pieces.polygons) < 2:
        return base, 1
    pairs, shared = _neighbours(pieces, 1e-6 * swath_width_m)
    slots = _local_slots(pieces, swath_width_m, turn_m, WINDOW_SWATHS * swath_width_m)
    regions = _Regions(pieces, pairs, shared, swath_width_m, turn_m)
    regions.join_same(slots)
    regions.merge_while_cheaper()
    regions.absorb_tiny(TINY_REGION_SWATHS2 * swath_width_m**2)
    groups = regions.by_slot()
    if list(groups) == [_GLOBAL_SLOT]:
        return base, 1
    cells = _decompose_groups(base, pieces, groups, global_angle_rad)
    cost = cells_cost_estimate(cells, swath_width_m, turn_m)
    worse = cost >= cells_cost_estimate(base, swath_width_m, turn_m)
    if fall_back and worse:
        return base, 1
    return cells, len(regions.members)


# ------------------------------------------------------------------------------ pieces


def _cut(cells: list[MonotoneCell], rotated: MultiPolygon | Polygon, min_length: float) -> _Pieces:
    """Every cell cut at breakpoints into pieces at least ``min_length`` long (and at every
    jump of its boundary, so a piece's sides are its only vertical edges); ``rotated`` is the
    outline in the cells' frame."""
    cell_ids, firsts, lasts = [], [], []
    for c, cell in enumerate(cells):
        x = cell.x
        start = 0
        for i in range(1, len(x)):
            jump = i + 1 < len(x) and x[i + 1] == x[i]
            if jump or x[i] - x[start] >= min_length or i == len(x) - 1:
                if x[i] > x[start]:
                    cell_ids.append(c)
                    firsts.append(start)
                    lasts.append(i)
                start = i + 1 if jump else i
    along, across = _shore_projections(cells, cell_ids, firsts, lasts)
    polygons, area, centre, left, right = [], [], [], [], []
    for c, i, j in zip(cell_ids, firsts, lasts, strict=True):
        x, b, t = cells[c].x[i : j + 1], cells[c].bottom[i : j + 1], cells[c].top[i : j + 1]
        polygons.append(
            Polygon(np.concatenate([np.column_stack([x, b]), np.column_stack([x, t])[::-1]]))
        )
        h = t - b
        a = float(np.trapezoid(h, x))
        area.append(a)
        mid = 0.5 * (t + b)
        w = max(a, 1e-12)
        centre.append((float(np.trapezoid(h * x, x)) / w, float(np.trapezoid(h * mid, x)) / w))
        left.append((x[0], b[0], t[0]))
        right.append((x[-1], b[-1], t[-1]))
    return _Pieces(
        np.array(cell_ids, dtype=np.int64),
        np.array(firsts, dtype=np.int64),
        np.array(lasts, dtype=np.int64),
        polygons,
        np.array(area),
        along,
        across,
        _critical_counts(rotated, polygons),
        np.array(centre).reshape(-1, 2),
        np.array(left).reshape(-1, 3),
        np.array(right).reshape(-1, 3),
    )


def _critical_counts(rotated: MultiPolygon | Polygon, polygons: list[Polygon]) -> np.ndarray:
    """Per piece and direction, the outline's vertices in it where the boundary turns back
    across that direction (a sweep across it starts or ends a cell there)."""
    counts = np.zeros((len(polygons), len(_PHI)))
    if not polygons:
        return counts
    across = np.column_stack([-np.sin(_PHI), np.cos(_PHI)])  # (K, 2)
    points, turns = [], []
    for ring in shapely.get_rings(shapely.get_parts(rotated)):
        xy = shapely.get_coordinates(ring)[:-1]
        sweep = xy @ across.T  # (m, K)
        before = sweep - np.roll(sweep, 1, axis=0)
        after = np.roll(sweep, -1, axis=0) - sweep
        points.append(xy)
        turns.append(before * after < 0)
    xy, turn = np.concatenate(points), np.concatenate(turns)
    hit_point, hit_piece = shapely.STRtree(polygons).query(
        shapely.points(xy), predicate="intersects"
    )
    point, first = np.unique(hit_point, return_index=True)
    np.add.at(counts, hit_piece[first], turn[point].astype(float))
    return counts


def _shore_projections(
    cells: list[MonotoneCell], cell_ids: list[int], first: list[int], last: list[int]
) -> tuple[np.ndarray, np.ndarray]:
    """Each piece's bottom and top edges projected along and across every direction."""
    dx, dy_bottom, dy_top, owner = [], [], [], []
    for k, (c, i, j) in enumerate(zip(cell_ids, first, last, strict=True)):
        cell = cells[c]
        dx.append(np.diff(cell.x[i : j + 1]))
        dy_bottom.append(np.diff(cell.bottom[i : j + 1]))
        dy_top.append(np.diff(cell.top[i : j + 1]))
        owner.append(np.full(j - i, k))
    if not dx:
        empty = np.zeros((0, len(_PHI)))
        return empty, empty
    ex = np.tile(np.concatenate(dx), 2)
    ey = np.concatenate([np.concatenate(dy_bottom), np.concatenate(dy_top)])
    piece = np.tile(np.concatenate(owner), 2)
    c, s = np.cos(_PHI), np.sin(_PHI)
    along_e = np.abs(np.outer(ex, c) + np.outer(ey, s))
    across_e = np.abs(np.outer(ey, c) - np.outer(ex, s))
    n = len(cell_ids)
    along = np.zeros((n, len(_PHI)))
    across = np.zeros((n, len(_PHI)))
    np.add.at(along, piece, along_e)
    np.add.at(across, piece, across_e)
    return along, across


def _neighbours(pieces: _Pieces, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of pieces sharing a side (one's right, the other's left, at the same x), with the
    length they share."""
    lefts: dict[float, list[int]] = {}
    for k, x in enumerate(pieces.left[:, 0]):
        lefts.setdefault(float(x), []).append(k)
    pairs, shared = [], []
    for k, (x, lo, hi) in enumerate(pieces.right):
        for m in lefts.get(float(x), ()):
            overlap = min(hi, pieces.left[m, 2]) - max(lo, pieces.left[m, 1])
            if overlap > tol:
                pairs.append((k, m))
                shared.append(overlap)
    return np.array(pairs, dtype=np.int64).reshape(-1, 2), np.array(shared)


def _local_slots(
    pieces: _Pieces, swath_width_m: float, turn_m: float, radius_m: float
) -> np.ndarray:
    """Each piece's direction slot: the cheapest for the shore within ``radius_m`` of it, or
    the global one unless another is ``KEEP_GLOBAL_SHARE`` cheaper."""
    n = len(pieces.polygons)
    near = cKDTree(pieces.centre).query_pairs(radius_m, output_type="ndarray")
    rows = np.concatenate([near[:, 0], near[:, 1], np.arange(n)])
    cols = np.concatenate([near[:, 1], near[:, 0], np.arange(n)])
    window = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n)).tocsr()
    cost = sweep_cost(
        window @ pieces.area,
        window @ pieces.along,
        window @ pieces.across,
        window @ pieces.critical,
        swath_width_m,
        turn_m,
    )
    best = np.argmin(cost, axis=1)
    keep = cost[:, _GLOBAL_SLOT] <= (1.0 + KEEP_GLOBAL_SHARE) * cost[np.arange(n), best]
    return np.where(keep, _GLOBAL_SLOT, best)


# ------------------------------------------------------------------------------ regions


class _Regions:
    """Pieces grouped into regions: each region's summed figures (rows of arrays indexed by
    the region's first piece), its direction slot, members and borders."""

    def __init__(
        self,
        pieces: _Pieces,
        pairs: np.ndarray,
        shared: np.ndarray,
        swath_width_m: float,
        turn_m: float,
    ) -> None:
        self.w, self.turn = swath_width_m, turn_m
        n = len(pieces.polygons)
        self.members: dict[int, list[int]] = {k: [k] for k in range(n)}
        self.area = pieces.area.copy()
        self.along = pieces.along.copy()
        self.across = pieces.across.copy()
        self.critical = pieces.critical.copy()
        self.sides = pieces.side_length.copy()
        self.slots = np.full(n, _GLOBAL_SLOT)
        self.version = np.zeros(n, dtype=np.int64)
        self.border: dict[int, dict[int, float]] = {k: {} for k in range(n)}
        for (a, b), length in zip(pairs.tolist(), shared.tolist(), strict=True):
            self.border[a][b] = self.border[a].get(b, 0.0) + length
            self.border[b][a] = self.border[b].get(a, 0.0) + length

    def _costs(self, a: int, others: np.ndarray, slots: np.ndarray) -> np.ndarray:
        """Estimate of ``a`` merged with each of ``others`` (all ``a``'s if empty), at ``slots``."""
        shared = np.array([self.border[a][b] for b in others.tolist()])
        sides = self.sides[a] + self.sides[others] - 2.0 * shared
        row = np.arange(len(others))
        return (
            sweep_cost(
                self.area[a] + self.area[others],
                (self.along[a] + self.along[others])[row, slots] + sides * _SIN[slots],
                (self.across[a] + self.across[others])[row, slots] + sides * _COS[slots],
                (self.critical[a] + self.critical[others])[row, slots],
                self.w,
                self.turn,
                per_row=True,
            )
            + REGION_COST_TURNS * self.turn
        )

    def own_costs(self, regions: np.ndarray) -> np.ndarray:
        """Estimate of each region at its own slot, with its entry fee."""
        slots = self.slots[regions]
        return (
            sweep_cost(
                self.area[regions],
                self.along[regions, slots] + self.sides[regions] * _SIN[slots],
                self.across[regions, slots] + self.sides[regions] * _COS[slots],
                self.critical[regions, slots],
                self.w,
                self.turn,
                per_row=True,
            )
            + REGION_COST_TURNS * self.turn
        )

    def merge(self, a: int, b: int, slot: int | None = None) -> None:
        """Region ``b`` into ``a``, swept at ``slot`` (default: a's)."""
        if slot is not None:
            self.slots[a] = slot
        self.sides[a] += self.sides[b] - 2.0 * self.border[a][b]
        self.area[a] += self.area[b]
        self.along[a] += self.along[b]
        self.across[a] += self.across[b]
        self.critical[a] += self.critical[b]
        self.members[a] += self.members.pop(b)
        del self.border[a][b]
        for other, length in self.border.pop(b).items():
            if other == a:
                continue
            del self.border[other][b]
            self.border[a][other] = self.border[a].get(other, 0.0) + length
            self.border[other][a] = self.border[a][other]
        self.version[a] += 1

    def join_same(self, slots: np.ndarray) -> None:
        """Each piece at its slot; neighbouring pieces of one slot become one region."""
        self.slots = slots.copy()
        for a in list(self.members):
            while a in self.members:
                same = [other for other in self.border[a] if slots[other] == slots[a]]
                if not same:
                    break
                for other in same:
                    self.merge(a, other)

    def merge_while_cheaper(self) -> None:
        """Merge the pair of neighbours that saves most, while merging saves anything. The
        merged region is swept in the direction of the larger of the two: a merge never turns
        a large region to a direction the estimate alone would pick."""
        heap: list[tuple[float, int, int, int, int, int]] = []
        ids = np.array(list(self.members))
        own = np.zeros(len(self.area))
        own[ids] = self.own_costs(ids)

        def push(a: int) -> None:
            others = np.array(list(self.border[a]), dtype=np.int64)
            if not len(others):
                return
            slots = np.where(self.area[others] > self.area[a], self.slots[others], self.slots[a])
            gains = own[a] + own[others] - self._costs(a, others, slots)
            for b, slot, gain in zip(others.tolist(), slots.tolist(), gains.tolist(), strict=True):
                if gain > 0:
                    va, vb = int(self.version[a]), int(self.version[b])
                    heapq.heappush(heap, (-gain, a, b, slot, va, vb))

        for a in ids.tolist():
            push(a)
        while heap:
            _, a, b, slot, va, vb = heapq.heappop(heap)
            if a not in self.members or b not in self.members:
                continue
            if self.version[a] != va or self.version[b] != vb:
                continue
            self.merge(a, b, slot)
            own[a] = self.own_costs(np.array([a]))[0]
            push(a)

    def absorb_tiny(self, min_area: float) -> None:
        """Regions below ``min_area`` join the neighbour they share the longest border with."""
        for r in sorted(self.members, key=lambda r: self.area[r]):
            if r in self.members and self.area[r] < min_area and self.border[r]:
                host = max(self.border[r], key=self.border[r].__getitem__)
                self.merge(host, r)

    def by_slot(self) -> dict[int, list[int]]:
        """Pieces of each direction slot in use."""
        groups: dict[int, list[int]] = {}
        for r, members in self.members.items():
            groups.setdefault(int(self.slots[r]), []).extend(members)
        return groups


# ------------------------------------------------------------------------------ cells


def _decompose_groups(
    base: list[MonotoneCell],
    pieces: _Pieces,
    groups: dict[int, list[int]],
    global_angle_rad: float,
) -> list[MonotoneCell]:
    """Cells of every slot's pieces, renumbered across the lake: the global slot's pieces are
    slices of the global cells as they are; every other slot's pieces are joined (in the
    metric frame) and decomposed at that slot's direction."""
    back = global_angle_rad - math.pi / 2
    cells = _slices(base, pieces, sorted(groups.get(_GLOBAL_SLOT, [])))
    for slot, members in sorted(groups.items()):
        if slot == _GLOBAL_SLOT:
            continue
        region = shapely.union_all([pieces.polygons[k] for k in members], grid_size=_GRID_M)
        metric = shapely.transform(region, lambda xy: rotate_xy(xy, back))
        angle = (float(_PHI[slot]) + back) % math.pi
        for cell in decompose(MultiPolygon(_without_slivers(metric)), angle):
            cells.append(
                MonotoneCell(len(cells), cell.x, cell.bottom, cell.top, cell.sweep_angle_rad)
            )
    return cells


def _slices(base: list[MonotoneCell], pieces: _Pieces, members: list[int]) -> list[MonotoneCell]:
    """Runs of consecutive pieces of one global cell, as cells of their own."""
    cells: list[MonotoneCell] = []
    k = 0
    while k < len(members):
        m = k
        c = pieces.cell[members[k]]
        while (
            m + 1 < len(members)
            and pieces.cell[members[m + 1]] == c
            and pieces.first[members[m + 1]] <= pieces.last[members[m]] + 1  # or past a jump
        ):
            m += 1
        cell = base[int(c)]
        i, j = int(pieces.first[members[k]]), int(pieces.last[members[m]]) + 1
        cells.append(
            MonotoneCell(
                len(cells), cell.x[i:j], cell.bottom[i:j], cell.top[i:j], cell.sweep_angle_rad
            )
        )
        k = m + 1
    return cells


def _without_slivers(region: MultiPolygon | Polygon) -> list[Polygon]:
    """The region's polygons without the hair-thin holes left where pieces' sides meet."""
    out = []
    for part in shapely.get_parts(region):
        if not isinstance(part, Polygon) or part.area <= 0:
            continue
        holes = [h for h in part.interiors if Polygon(h).area > _GRID_M * part.length]
        out.append(Polygon(part.exterior, holes))
    return out
