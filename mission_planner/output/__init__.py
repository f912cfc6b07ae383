"""output: a plan as files: path GeoJSON, plan.json, a plot, a map page (written by
mission_planner.fileio)."""

from mission_planner.output.html_map import plan_html
from mission_planner.output.path_geojson import path_feature_collection
from mission_planner.output.plan_json import plan_to_json, read_plan_json
from mission_planner.output.plot import plot_plan

__all__ = [
    "path_feature_collection",
    "plan_html",
    "plan_to_json",
    "plot_plan",
    "read_plan_json",
]
