"""plan.png: the lake, its islands, the passes, the path and the start, in metres."""

from __future__ import annotations

import io
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import LineCollection

from mission_planner.output.path_geojson import run_polylines

__all__ = ["plot_plan"]

_FLEET_COLOURS = ("#1d3557", "#e76f51", "#2a9d8f", "#8338ec", "#e9c46a", "#6d597a")


def plot_plan(plan: Any, *, dpi: int = 150) -> bytes:
    """PNG bytes of a Plan."""
    fig, ax = plt.subplots(figsize=(10, 8))
    for poly in plan.area.polygon.geoms:
        ax.fill(*poly.exterior.xy, color="#cfe8fb", zorder=0)
        ax.plot(*poly.exterior.xy, color="#2a6f97", lw=0.5, zorder=1)
        for hole in poly.interiors:
            ax.fill(*hole.xy, color="#d9c9a3", zorder=1)
            ax.plot(*hole.xy, color="#7f6a3c", lw=0.5, zorder=1)
    chord = max(plan.turn_radius_m, 1.0) * 0.01
    single = len(plan.paths) == 1
    for v, path in enumerate(plan.paths):
        runs = run_polylines(path, chord_error_m=chord)
        cover = [xy for kind, xy, _ in runs if kind == "coverage"]
        transit = [xy for kind, xy, _ in runs if kind == "transit"]
        colour = "#1d3557" if single else _FLEET_COLOURS[v % len(_FLEET_COLOURS)]
        ax.add_collection(
            LineCollection(
                transit,
                colors="#f4a261" if single else colour,
                linewidths=0.6,
                linestyles="solid" if single else "dashed",
                zorder=2,
            )
        )
        ax.add_collection(LineCollection(cover, colors=colour, linewidths=0.8, zorder=3))
        if not single:
            ax.plot([], [], color=colour, label=f"vehicle {v + 1}")
    start = plan.tours[0].start
    ax.plot(start.x_m, start.y_m, marker="*", color="#e63946", ms=14, zorder=4, ls="none")
    ax.set_aspect("equal")
    ax.autoscale_view()
    s = plan.summary
    ax.set_title(
        f"{s.passes} passes in {s.cells} cells, total {s.total_length_m / 1000:.2f} km "
        f"(transit {s.transit_length_m / 1000:.2f} km), "
        f"coverage {100 * s.coverage_fraction:.2f} %",
        fontsize=10,
    )
    ax.set_xlabel(f"easting m (EPSG:{plan.area.epsg})")
    ax.set_ylabel("northing m")
    if single:
        ax.plot([], [], color="#1d3557", label="coverage")
        ax.plot([], [], color="#f4a261", label="transit")
    ax.plot([], [], marker="*", color="#e63946", ls="none", label="start")
    ax.legend(loc="best", fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()
