"""Helpers shared by the benchmarks: where the lakes are, one fresh process per case, tables."""

from __future__ import annotations

import json
import multiprocessing as mp
import resource
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SHARED_GEODATA = ROOT.parent / "shared" / "geodata"
RESULTS = ROOT / "bench" / "results"


def shared_lakes() -> list[Path]:
    if not SHARED_GEODATA.is_dir():
        sys.exit(f"bench needs the shared lakes in {SHARED_GEODATA}")
    return sorted(SHARED_GEODATA.glob("*.geojson"))


def _child(fn: Callable[..., dict[str, Any]], args: tuple, queue: Any) -> None:
    try:
        row = fn(*args)
        row["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        queue.put(row)
    except Exception as exc:  # a failed case is a row of the table, not a crashed bench
        queue.put({"error": f"{type(exc).__name__}: {exc}"})


def in_fresh_process(
    fn: Callable[..., dict[str, Any]], *args: Any, timeout_s: float = 1800
) -> dict[str, Any]:
    """Run ``fn(*args)`` in a new process, so its peak memory is its own; add peak_rss_mb."""
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_child, args=(fn, args, queue))
    proc.start()
    proc.join(timeout_s)
    if proc.is_alive():
        proc.kill()
        return {"error": f"timed out after {timeout_s:.0f} s"}
    return queue.get() if not queue.empty() else {"error": f"exit code {proc.exitcode}"}


def print_table(rows: list[dict[str, Any]], columns: list[tuple[str, str, str]]) -> str:
    """A markdown table: columns are (key, header, format)."""
    head = "| " + " | ".join(h for _, h, _ in columns) + " |"
    rule = "|" + "|".join("---" for _ in columns) + "|"
    lines = [head, rule]
    for r in rows:
        cells = []
        for key, _, fmt in columns:
            v = r.get(key)
            cells.append("-" if v is None else (format(v, fmt) if fmt else str(v)))
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines)
    print(text)
    return text


def write_results(name: str, rows: list[dict[str, Any]], table: str) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{name}.json").write_text(json.dumps(rows, indent=1) + "\n")
    (RESULTS / f"{name}.md").write_text(table + "\n")


def shore_sites(area: Any, passes: Any, k: int) -> tuple:
    """The shore points nearest k k-means centroids of the pass midpoints (seed 0), lon/lat."""
    import numpy as np
    from scipy.cluster.vq import kmeans2

    mids = np.array([((p.a[0] + p.b[0]) / 2, (p.a[1] + p.b[1]) / 2) for p in passes])
    centres, _ = kmeans2(mids, k, seed=0, minit="++")
    return _nearest_shore_lonlat(area, centres)


def _nearest_shore_lonlat(area: Any, points: Any) -> tuple:
    """The lake's shore point nearest each of ``points`` ((n, 2) metres), lon/lat."""
    import numpy as np
    from shapely.geometry import Point
    from shapely.ops import nearest_points

    shore = [nearest_points(area.polygon.boundary, Point(c))[0] for c in points]
    lon, lat = area.to_lonlat(np.array([p.x for p in shore]), np.array([p.y for p in shore]))
    return tuple((float(a), float(b)) for a, b in zip(lon, lat, strict=True))


def water_sites(result: Any, k: int) -> tuple[tuple[tuple[float, float], ...], float]:
    """k launch sites by water distance (a boat plan's), lon/lat, and the farthest pass end
    from its nearest site by water (metres): the shore by the pass end nearest the passes'
    centre first, then again and again by the pass end farthest by water from every site so
    far (farthest-first: within twice the least such farthest distance k sites can have). On
    a labyrinth of islands the nearest shore point of a k-means centroid can be a long way
    round by water from the passes it was to serve. Pass ends, not midpoints: a sortie drives
    out to an end, and one of Lake Saimaa's passes is 62.8 km long."""
    import numpy as np

    mesh = result.transits.mesh
    ends = np.array([e for p in result.passes for e in (p.a, p.b)], dtype=float)
    chosen = [int(np.argmin(np.hypot(*(ends - ends.mean(axis=0)).T)))]
    far = mesh.distances_from(tuple(ends[chosen[0]]), ends)
    while len(chosen) < k:
        nxt = int(np.argmax(np.where(np.isfinite(far), far, -1.0)))
        chosen.append(nxt)
        far = np.minimum(far, mesh.distances_from(tuple(ends[nxt]), ends))
    sites = _nearest_shore_lonlat(result.area, ends[chosen])
    return sites, float(np.max(far[np.isfinite(far)]))
