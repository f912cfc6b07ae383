"""Pictures and tables of blind-coverage results: CCR heat maps and coverage against θmax.

The heat map (like the thesis's Figure 1.4) colours each raster cell by how many motions of
the plan certainly cover it; the coverage plot (like Figure 5.13) draws the CCR fraction of
both planners and the Theorem 3 bound against θmax. Figures render to PNG bytes (no pyplot),
so the caller decides where they go.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import numpy as np
from matplotlib.colors import ListedColormap, LogNorm
from matplotlib.figure import Figure

from mission_planner.blind.pipeline import BlindResult
from mission_planner.blind.raster import ccr_cells

__all__ = ["coverage_counts", "coverage_plot_png", "coverage_table", "heatmap_png"]


def coverage_counts(result: BlindResult, planner: str) -> np.ndarray:
    """(ny, nx) number of the plan's motions whose CCR holds each cell centre."""
    g = result.graph
    grid = result.grid
    ids, times = np.unique(result.plans[planner].plan.edges, return_counts=True)
    count = np.zeros(grid.size, dtype=np.int64)
    for lo in range(0, ids.size, 4096):
        e = ids[lo : lo + 4096]
        off, cells = ccr_cells(
            grid,
            g.nodes.p[g.src[e]],
            g.land_left[e],
            g.nodes.q[g.src[e]],
            g.land_right[e],
            result.radius_m,
        )
        np.add.at(count, cells, np.repeat(times[lo : lo + 4096], np.diff(off)))
    return count.reshape(grid.ny, grid.nx)


def _png(fig: Figure) -> bytes:
    """Render without pyplot (no global backend switch, no figure registry)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    return buf.getvalue()


def heatmap_png(result: BlindResult, planner: str, title: str = "") -> bytes:
    """PNG of the CCR heat map of one plan, walls in black, the start in red (metres)."""
    grid = result.grid
    counts = coverage_counts(result, planner).astype(float)
    inside = grid.inside.reshape(grid.ny, grid.nx)
    shown = np.where(counts > 0, counts, np.nan)
    base = np.where(inside & (counts == 0), 1.0, np.nan)
    ext = (grid.x0, grid.x0 + grid.nx * grid.cell_m, grid.y0, grid.y0 + grid.ny * grid.cell_m)
    fig = Figure(figsize=(7, 7 * grid.ny / max(grid.nx, 1) + 0.8))
    ax = fig.subplots()
    ax.imshow(base, origin="lower", extent=ext, cmap=ListedColormap(["#e6e6e6"]), vmin=0, vmax=1)
    vmax = max(2.0, float(np.nanmax(shown)) if np.isfinite(shown).any() else 2.0)
    im = ax.imshow(
        shown,
        origin="lower",
        extent=ext,
        cmap="viridis",
        interpolation="nearest",
        norm=LogNorm(vmin=1.0, vmax=vmax),
    )
    env = result.cspace.environment
    for ring in [env.exterior, *env.interiors]:
        x, y = ring.xy
        ax.plot(x, y, color="black", lw=1.2)
    ax.plot(*result.start.xy_m, "o", color="red", ms=5, label="start")
    rep = result.plans[planner]
    ax.set_title(
        title
        or f"θmax = {result.theta_deg:g}°, r = {result.radius_m:g} m: CCR {rep.ccr_fraction:.1%} "
        f"of W ({rep.ccr_fraction_of_bound:.1%} of the bound)\n{planner} plan, "
        f"{rep.n_actions} actions",
        fontsize=10,
    )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    fig.colorbar(im, ax=ax, shrink=0.7, label="motions certainly covering the cell (grey: none)")
    return _png(fig)


def coverage_table(results: Sequence[BlindResult]) -> list[dict]:
    """One row per θmax: CCR fractions of both planners, plan lengths and the bound."""
    rows = []
    for res in results:
        row: dict = {
            "theta_max_deg": res.theta_deg,
            "bound_fraction": res.bound_fraction,
            "graph_nodes": res.graph.nodes.size,
            "graph_edges": res.graph.size,
        }
        for name, rep in res.plans.items():
            row[f"{name}_ccr_fraction"] = rep.ccr_fraction
            row[f"{name}_ccr_fraction_of_bound"] = rep.ccr_fraction_of_bound
            row[f"{name}_actions"] = rep.n_actions
        rows.append(row)
    return rows


def coverage_plot_png(results: Sequence[BlindResult], title: str = "") -> bytes:
    """PNG of coverage fraction against θmax (both planners and the Theorem 3 bound)."""
    th = [r.theta_deg for r in results]
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    ax.plot(th, [r.bound_fraction for r in results], "k--", label="bound (Theorem 3)")
    names = list(results[0].plans) if results else []
    for name, marker in zip(names, "os^v", strict=False):
        ax.plot(th, [r.plans[name].ccr_fraction for r in results], marker + "-", label=name)
    ax.set_xlabel("θmax (degrees)")
    ax.set_ylabel("certainly covered fraction of W")
    ax.set_ylim(0, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(title or "Coverage against θmax")
    return _png(fig)
