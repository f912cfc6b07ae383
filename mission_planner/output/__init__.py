"""output: a plan written as files (path GeoJSON, plan.json, a plot), always atomically."""

from mission_planner.output.atomic import OutputSet, write_atomic
from mission_planner.output.path_geojson import path_feature_collection
from mission_planner.output.plan_json import plan_to_json, read_plan_json
from mission_planner.output.plot import plot_plan

__all__ = [
    "OutputSet",
    "path_feature_collection",
    "plan_to_json",
    "plot_plan",
    "read_plan_json",
    "write_atomic",
]
