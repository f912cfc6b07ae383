"""Blind coverage: guaranteed covered regions for a robot with only a compass and a bump sensor.

The thesis's second system (chapter 5). A disk robot of radius r turns to a commanded heading
(with an unknown error of at most θmax) and drives until it bumps. Stages, each a plain
function: ``configuration_space`` -> ``make_nodes`` -> ``build_graph`` -> ``make_plan``
(``PLANNERS``: "thesis", "greedy") -> ``plan_ccr``; ``plan_blind`` strings them together and
``monte_carlo`` checks the guarantee by simulation on the same discretised walls.
"""

from mission_planner.blind.cspace import Boundary, CSpace, configuration_space
from mission_planner.blind.graph import (
    THESIS_LAYERS,
    Layer,
    MotionGraph,
    Nodes,
    build_graph,
    make_nodes,
    scaled_layers,
)
from mission_planner.blind.motion import (
    Motion,
    bound_distance,
    coverable_region,
    motion_ccr,
    motion_ccrs,
    predict_motion,
)
from mission_planner.blind.pipeline import (
    BlindResult,
    PlanReport,
    Prepared,
    StartPoint,
    plan_blind,
    plan_ccr,
    prepare,
    snap_start,
)
from mission_planner.blind.planner import (
    PLANNERS,
    BlindPlan,
    make_plan,
    plan_greedy,
    plan_thesis,
    reachability,
    shorten,
)
from mission_planner.blind.rays import RayHits, shoot_ray
from mission_planner.blind.simulate import MODES, MonteCarloReport, monte_carlo

__all__ = [
    "MODES",
    "PLANNERS",
    "THESIS_LAYERS",
    "BlindPlan",
    "BlindResult",
    "Boundary",
    "CSpace",
    "Layer",
    "MonteCarloReport",
    "Motion",
    "MotionGraph",
    "Nodes",
    "PlanReport",
    "Prepared",
    "RayHits",
    "StartPoint",
    "bound_distance",
    "build_graph",
    "configuration_space",
    "coverable_region",
    "make_nodes",
    "make_plan",
    "monte_carlo",
    "motion_ccr",
    "motion_ccrs",
    "plan_blind",
    "plan_ccr",
    "plan_greedy",
    "plan_thesis",
    "predict_motion",
    "prepare",
    "reachability",
    "scaled_layers",
    "shoot_ray",
    "shorten",
    "snap_start",
]
