"""plan.json: everything needed to rebuild the path and make a mission later (metres + CRS)."""

from __future__ import annotations

import json
from pathlib import Path as FilePath
from typing import Any

import numpy as np
import shapely.geometry

from mission_planner.coverage.types import Arc, Path, Pose, Segment, Straight
from mission_planner.errors import InvalidOption

__all__ = ["PLAN_FORMAT", "plan_to_json", "read_plan_json", "segment_from_json", "segment_to_json"]

PLAN_FORMAT = "mission-planner/plan"
PLAN_VERSION = 1


def segment_to_json(seg: Segment) -> dict[str, Any]:
    s = seg.start
    base = {"kind": seg.kind, "x_m": s.x_m, "y_m": s.y_m, "heading_rad": s.heading_rad}
    if isinstance(seg, Arc):
        return base | {
            "type": "arc",
            "radius_m": seg.radius_m,
            "turn": seg.turn,
            "angle_rad": seg.angle_rad,
        }
    lead = {"lead_in": True} if seg.lead_in else {}
    return base | {"type": "straight", "length_m": seg.length_m} | lead


def segment_from_json(d: dict[str, Any]) -> Segment:
    start = Pose(float(d["x_m"]), float(d["y_m"]), float(d["heading_rad"]))
    if d["type"] == "arc":
        return Arc(start, float(d["radius_m"]), int(d["turn"]), float(d["angle_rad"]), d["kind"])
    return Straight(start, float(d["length_m"]), d["kind"], bool(d.get("lead_in", False)))


def plan_to_json(plan: Any, parameters: dict[str, Any] | None = None) -> str:
    """Serialise a Plan (see mission_planner.planner.Plan); ``parameters`` are added to its
    own (the CLI's: the sensor the swath came from, the vehicle's turn radius and headroom)."""
    area = plan.area
    sx, sy = plan.tours[0].start.x_m, plan.tours[0].start.y_m
    lon, lat = area.to_lonlat(np.array([sx]), np.array([sy]))
    doc = {
        "format": PLAN_FORMAT,
        "version": PLAN_VERSION,
        "crs": f"EPSG:{area.epsg}",
        "parameters": {
            "swath_width_m": plan.swath_width_m,
            "turn_radius_m": plan.turn_radius_m,
            "sweep_angle_deg": float(np.degrees(plan.sweep_angle_rad)),
        }
        | (parameters or {}),
        "summary": plan.summary.to_dict(),
        "timings_s": plan.timings_s,
        "start": {"x_m": sx, "y_m": sy, "lon": float(lon[0]), "lat": float(lat[0])},
        # The outline as given (lon/lat): what `resume` rebuilds a boat's water from.
        "lake": shapely.geometry.mapping(area.lonlat),
        "passes": [
            {
                "index": p.index,
                "cell": p.cell_index,
                "a": list(p.a),
                "b": list(p.b),
                "width_m": p.width_m,
            }
            for p in plan.passes
        ],
        "vehicles": [
            {
                "vehicle": i + 1,
                "tour": [{"pass": s.pass_index, "reverse": s.reverse} for s in tour.steps],
                "path": [segment_to_json(s) for s in path.segments],
            }
            for i, (tour, path) in enumerate(zip(plan.tours, plan.paths, strict=True))
        ],
    }
    return json.dumps(doc, indent=1)


def read_plan_json(source: str | FilePath) -> tuple[list[Path], int, dict[str, Any]]:
    """(one path per vehicle, EPSG code, whole document) from a ``plan_to_json`` plan.json."""
    try:
        doc = json.loads(FilePath(source).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise InvalidOption(f"{source}: cannot read plan.json ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != PLAN_FORMAT:
        raise InvalidOption(f"{source}: not a mission-planner plan.json")
    crs = str(doc["crs"])
    if not crs.startswith("EPSG:"):
        raise InvalidOption(f"{source}: unsupported crs {crs!r}")
    try:
        paths = [Path(tuple(segment_from_json(d) for d in v["path"])) for v in doc["vehicles"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidOption(f"{source}: malformed plan.json path ({exc})") from None
    return paths, int(crs.removeprefix("EPSG:")), doc
