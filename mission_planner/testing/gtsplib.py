"""Read GTSPLIB instances (TSPLIB files with a ``GTSP_SET_SECTION``) and their reference values.

The distances follow the TSPLIB95 integer definitions exactly (``nint`` for EUC_2D, ceiling for
CEIL_2D, the pseudo-Euclidean ATT rule and the GEO great-circle rule with truncated degrees), so
tour costs compare directly with the published optima. Used by the solver tests and
``bench/gtsplib.py``; it is test tooling, not part of the planner.
"""

from __future__ import annotations

import csv
from os import PathLike
from pathlib import Path

import numpy as np

from mission_planner.coverage.solvers.problem import GtspProblem

__all__ = ["read_gtsp", "read_values", "tsplib_distances"]

_SECTIONS = {"NODE_COORD_SECTION", "EDGE_WEIGHT_SECTION", "GTSP_SET_SECTION"}
_GEO_PI = 3.141592  # TSPLIB95 uses this truncated value of pi for GEO
_GEO_RADIUS_KM = 6378.388
_SKIPPED_SECTIONS = {"DISPLAY_DATA_SECTION", "FIXED_EDGES_SECTION", "TOUR_SECTION"}


def read_gtsp(path: str | PathLike[str]) -> GtspProblem:
    """The GTSP instance in ``path`` as a :class:`GtspProblem` (vertex ids 0-based).

    Clusters keep the file's set order; the diagonal is set to 0 (TSPLIB ignores it, and an
    EXPLICIT file may hold a large sentinel there).
    """
    header, sections = _parse(Path(path))
    n = int(header["DIMENSION"])
    kind = header.get("EDGE_WEIGHT_TYPE", "").upper()
    if kind == "EXPLICIT":
        fmt = header.get("EDGE_WEIGHT_FORMAT", "").upper()
        weights = _explicit_matrix(sections["EDGE_WEIGHT_SECTION"], n, fmt)
    else:
        tokens = sections.get("NODE_COORD_SECTION")
        if tokens is None:
            raise ValueError(f"{path}: EDGE_WEIGHT_TYPE {kind} needs a NODE_COORD_SECTION")
        coords = np.asarray(tokens, dtype=np.float64).reshape(n, -1)[:, 1:3]
        weights = tsplib_distances(coords, kind)
    np.fill_diagonal(weights, 0.0)
    clusters = _sets(sections.get("GTSP_SET_SECTION", []), n)
    declared = header.get("GTSP_SETS")
    if declared is not None and int(declared) != len(clusters):
        raise ValueError(f"{path}: GTSP_SETS says {declared} but {len(clusters)} sets were read")
    return GtspProblem(weights=weights, clusters=clusters)


def read_values(path: str | PathLike[str]) -> dict[str, tuple[float, str]]:
    """``{instance: (value, value_kind)}`` from a ``values.csv`` (GTSPLIB or dubins/ layout).

    ``value_kind`` is ``"optimal"`` where the value is proved, else ``"best_known"`` or
    ``"best_found"`` (an upper bound only).
    """
    out: dict[str, tuple[float, str]] = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            out[row["instance"]] = (float(row["value"]), row["value_kind"])
    return out


def tsplib_distances(coords: np.ndarray, kind: str) -> np.ndarray:
    """All-pairs TSPLIB95 integer distances (as float64) between ``coords`` rows (x, y).

    ``kind`` is one of EUC_2D, CEIL_2D, ATT or GEO (GEO coordinates are DDD.MM latitude,
    longitude).
    """
    kind = kind.upper()
    xy = np.asarray(coords, dtype=np.float64)
    if kind == "GEO":
        deg = np.trunc(xy)  # TSPLIB FAQ: (int) truncation, not nint
        rad = _GEO_PI * (deg + 5.0 * (xy - deg) / 3.0) / 180.0
        lat, lon = rad[:, 0], rad[:, 1]
        q1 = np.cos(lon[:, None] - lon[None, :])
        q2 = np.cos(lat[:, None] - lat[None, :])
        q3 = np.cos(lat[:, None] + lat[None, :])
        arg = np.clip(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0)
        return np.trunc(_GEO_RADIUS_KM * np.arccos(arg) + 1.0)
    dx = xy[:, None, 0] - xy[None, :, 0]
    dy = xy[:, None, 1] - xy[None, :, 1]
    sq = dx * dx + dy * dy
    if kind == "EUC_2D":
        return np.floor(np.sqrt(sq) + 0.5)
    if kind == "CEIL_2D":
        return np.ceil(np.sqrt(sq))
    if kind == "ATT":
        r = np.sqrt(sq / 10.0)
        t = np.floor(r + 0.5)
        return np.where(t < r, t + 1.0, t)
    raise ValueError(f"unsupported EDGE_WEIGHT_TYPE {kind!r}; use EUC_2D, CEIL_2D, ATT or GEO")


def _parse(path: Path) -> tuple[dict[str, str], dict[str, list[str]]]:
    header: dict[str, str] = {}
    sections: dict[str, list[str]] = {}
    current: list[str] | None = None
    for raw in path.read_text().splitlines():
        line = raw.strip()
        if not line:
            continue
        key = line.split(":", 1)[0].strip().upper()
        if key == "EOF":
            break
        if key in _SECTIONS or key in _SKIPPED_SECTIONS:
            current = sections.setdefault(key, []) if key in _SECTIONS else None
            continue
        if ":" in line and not line[0].isdigit() and line[0] not in "+-.":
            header[key] = line.split(":", 1)[1].strip()
            current = None
            continue
        if current is not None:
            current.extend(line.split())
    if "DIMENSION" not in header:
        raise ValueError(f"{path}: no DIMENSION line")
    return header, sections


def _explicit_matrix(tokens: list[str], n: int, fmt: str) -> np.ndarray:
    values = np.asarray(tokens, dtype=np.float64)
    if fmt == "FULL_MATRIX":
        if values.size != n * n:
            raise ValueError(f"FULL_MATRIX needs {n * n} weights, got {values.size}")
        return values.reshape(n, n).copy()
    # Triangular formats: the row formats list (row, col) pairs row by row; a COL format is the
    # transpose of the opposite ROW format, which for a symmetric matrix is the same thing.
    row_form = {
        "UPPER_ROW": ("upper", False),
        "LOWER_ROW": ("lower", False),
        "UPPER_DIAG_ROW": ("upper", True),
        "LOWER_DIAG_ROW": ("lower", True),
        "UPPER_COL": ("lower", False),
        "LOWER_COL": ("upper", False),
        "UPPER_DIAG_COL": ("lower", True),
        "LOWER_DIAG_COL": ("upper", True),
    }
    if fmt not in row_form:
        raise ValueError(f"unsupported EDGE_WEIGHT_FORMAT {fmt!r}")
    side, diag = row_form[fmt]
    k = 0 if diag else 1
    rows, cols = np.triu_indices(n, k) if side == "upper" else np.tril_indices(n, -k)
    if values.size != rows.size:
        raise ValueError(f"{fmt} needs {rows.size} weights for n={n}, got {values.size}")
    out = np.zeros((n, n), dtype=np.float64)
    out[rows, cols] = values
    out[cols, rows] = values
    return out


def _sets(tokens: list[str], n: int) -> tuple[np.ndarray, ...]:
    clusters: list[np.ndarray] = []
    members: list[int] = []
    expect_id = True
    for tok in tokens:
        value = int(tok)
        if expect_id:
            expect_id = False
            continue
        if value == -1:
            clusters.append(np.asarray(members, dtype=np.int64) - 1)
            members = []
            expect_id = True
            continue
        if not 1 <= value <= n:
            raise ValueError(f"GTSP_SET_SECTION names vertex {value}, outside 1..{n}")
        members.append(value)
    if members:
        raise ValueError("GTSP_SET_SECTION: the last set is not closed by -1")
    return tuple(clusters)
