"""plan.png: the lake, its islands, the passes, the path and the start, in metres.

A campaign's plot colours and numbers its sorties, draws their ways out and back dashed, marks
the launch sites, and has a scale bar and an arrow on each sortie's first pass.
"""

from __future__ import annotations

import io
import math
from typing import Any

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import LineCollection

from mission_planner.output.path_geojson import run_polylines

__all__ = ["plot_plan"]

_FLEET_COLOURS = ("#1d3557", "#e76f51", "#2a9d8f", "#8338ec", "#e9c46a", "#6d597a")


def plot_plan(plan: Any, *, dpi: int = 150, campaign: Any = None, net: Any = None) -> bytes:
    """PNG bytes of a Plan (and of its campaign's sorties, if it is flown as several, and of
    the fences and rally points of a safety net)."""
    fig, ax = plt.subplots(figsize=(10, 8))
    for poly in plan.area.polygon.geoms:
        ax.fill(*poly.exterior.xy, color="#cfe8fb", zorder=0)
        ax.plot(*poly.exterior.xy, color="#2a6f97", lw=0.5, zorder=1)
        for hole in poly.interiors:
            ax.fill(*hole.xy, color="#d9c9a3", zorder=1)
            ax.plot(*hole.xy, color="#7f6a3c", lw=0.5, zorder=1)
    chord = max(plan.turn_radius_m, 1.0) * 0.01
    single = len(plan.paths) == 1
    if campaign is not None:
        _plot_campaign(ax, campaign, chord)
    for v, path in enumerate(() if campaign is not None else plan.paths):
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
    if net is not None:
        _plot_net(ax, net)
    if campaign is None:
        start = plan.tours[0].start
        ax.plot(start.x_m, start.y_m, marker="*", color="#e63946", ms=14, zorder=4, ls="none")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.ticklabel_format(useOffset=False, style="plain")  # whole metres, no "1e6" offset
    _scale_bar(ax)
    s = plan.summary
    ax.set_title(
        f"{s.passes} passes in {s.cells} cells, total {s.total_length_m / 1000:.2f} km "
        f"(transit {s.transit_length_m / 1000:.2f} km), "
        f"coverage {100 * s.coverage_fraction:.2f} %",
        fontsize=10,
    )
    ax.set_xlabel(f"easting m (EPSG:{plan.area.epsg})")
    ax.set_ylabel("northing m")
    if campaign is not None:
        ax.plot([], [], color="grey", ls="dashed", label="ways out and back")
        ax.plot([], [], marker="*", color="#e63946", ls="none", label="launch site")
        ax.set_title(
            ax.get_title() + f"\n{len(campaign.sorties)} sorties, "
            f"{campaign.length_m / 1000:.2f} km as written",
            fontsize=10,
        )
    elif single:
        ax.plot([], [], color="#1d3557", label="coverage")
        ax.plot([], [], color="#f4a261", label="transit")
    if campaign is None:
        ax.plot([], [], marker="*", color="#e63946", ls="none", label="start")
    ax.legend(loc="best", fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def _plot_net(ax: Any, net: Any) -> None:
    """Fences in black (inclusions solid, exclusions dotted) and rally points as triangles."""
    many = len(net.sets) > 3  # one fence per sortie: drawn faint, so the sorties still show
    lw, alpha, ms = (0.4, 0.45, 2.5) if many else (0.7, 1.0, 4.0)
    for fenced in net.sets:
        for zone in fenced.zones_xy:
            ring = zone.shape.exterior
            style = "solid" if zone.inclusion else "dotted"
            ax.plot(*ring.xy, color="black", lw=lw, ls=style, alpha=alpha, zorder=4)
        if len(fenced.rally_xy):
            xy = fenced.rally_xy.T
            ax.plot(*xy, marker="^", color="#6a4c93", ms=ms, ls="none", alpha=alpha, zorder=5)
    if net.sets:
        ax.plot([], [], color="black", lw=0.7, label="fence (dotted: exclusions)")
        ax.plot([], [], marker="^", color="#6a4c93", ls="none", label="rally points")


def _plot_campaign(ax: Any, campaign: Any, chord: float) -> None:
    """Each sortie in its own colour, numbered, its ways dashed; the sites as stars."""
    cmap = plt.get_cmap("tab10")
    fleet = any(s.vehicle for s in campaign.sorties)  # labels say "vehicle.sortie"
    for k, sortie in enumerate(campaign.sorties):
        colour = cmap(k % cmap.N)
        runs = run_polylines(sortie.path, chord_error_m=chord)
        cover = [xy for kind, xy, _ in runs if kind == "coverage"]
        inner = [xy for kind, xy, _ in runs[1:-1] if kind == "transit"]
        ways = [xy for kind, xy, _ in (runs[0], runs[-1]) if kind == "transit"]
        ax.add_collection(LineCollection(inner, colors=[colour], linewidths=0.5, zorder=2))
        ax.add_collection(
            LineCollection(ways, colors=[colour], linewidths=0.8, linestyles="dashed", zorder=2)
        )
        ax.add_collection(LineCollection(cover, colors=[colour], linewidths=0.8, zorder=3))
        if cover:
            centre = np.concatenate(cover).mean(axis=0)
            label = str(sortie.number)
            if fleet:
                label = f"{sortie.vehicle + 1}.{sortie.number}"
            ax.text(
                *centre,
                label,
                fontsize=7,
                ha="center",
                va="center",
                zorder=5,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": colour, "lw": 0.6},
            )
            first = cover[0]
            if len(first) >= 2:
                mid = len(first) // 2
                a, b = first[max(mid - 1, 0)], first[mid]
                ax.annotate(
                    "",
                    xy=b,
                    xytext=a,
                    zorder=5,
                    arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.0},
                )
    for site in campaign.sites:
        ax.plot(*site.xy_m, marker="*", color="#e63946", ms=14, zorder=6, ls="none")
        ax.annotate(
            f"site {site.index + 1}",
            site.xy_m,
            xytext=(6, 6),
            textcoords="offset points",
            fontsize=8,
            zorder=6,
        )


def _scale_bar(ax: Any) -> None:
    """A bar of a round length (1, 2 or 5 x 10^k m) in the lower left corner."""
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    target = (x1 - x0) / 5
    if target <= 0:
        return
    power = 10 ** math.floor(math.log10(target))
    length = max(m * power for m in (1, 2, 5) if m * power <= target)
    x, y = x0 + 0.04 * (x1 - x0), y0 + 0.04 * (y1 - y0)
    ax.plot([x, x + length], [y, y], color="black", lw=3, zorder=7, solid_capstyle="butt")
    text = f"{length / 1000:g} km" if length >= 1000 else f"{length:g} m"
    ax.text(x + length / 2, y + 0.015 * (y1 - y0), text, ha="center", fontsize=8, zorder=7)
