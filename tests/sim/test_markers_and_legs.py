"""Pass markers in missions, and reading a mission's legs and passes back from them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mission_planner.coverage.types import COVERAGE
from mission_planner.errors import InvalidOption
from mission_planner.flown import FlownTrack, mission_geometry
from mission_planner.mission import PROFILES, MavCmd, build_mission
from mission_planner.mission.markers import PASS_END_TAG, pass_marker
from mission_planner.testing.survey import lawnmower_path
from tests.sim.sim_support import PROJ


def _mission(**kw):
    return build_mission(
        lawnmower_path(4), PROJ.to_lonlat, PROFILES["boat"], home_lonlat=PROJ.origin, **kw
    )


def test_markers_are_opt_in_and_sit_where_camera_triggers_do():
    plain = _mission()
    assert not any(it.command == MavCmd.JUMP_TAG for it in plain.items)
    tagged = _mission(pass_markers=True)
    camera = _mission(camera_trigger_m=10.0)
    assert len(tagged.items) == len(camera.items) == len(plain.items) + 8
    tags = [it for it in tagged.items if it.command == MavCmd.JUMP_TAG]
    assert [int(t.param1) for t in tags] == [v for k in range(1, 5) for v in (k, PASS_END_TAG + k)]
    for a, b in zip(tagged.items, camera.items, strict=True):
        assert (pass_marker(a) is None) == (pass_marker(b) is None)
        assert pass_marker(a) == pass_marker(b)
    both = _mission(pass_markers=True, camera_trigger_m=10.0)
    assert len(both.items) == len(camera.items)  # triggers already mark the passes


def test_geometry_finds_each_pass_on_its_planned_segment():
    path = lawnmower_path(4)
    for mission in (_mission(pass_markers=True), _mission(camera_trigger_m=5.0)):
        g = mission_geometry(mission, PROJ.to_xy)
        passes = [s for s in path.segments if s.kind == COVERAGE]
        assert len(g.passes) == len(passes)
        for run, seg in zip(g.passes, passes, strict=True):
            start, end = run.xy_m[0], run.xy_m[-1]
            assert math.hypot(start[0] - seg.start.x_m, start[1] - seg.start.y_m) < 0.05
            assert math.hypot(end[0] - seg.end.x_m, end[1] - seg.end.y_m) < 0.05
            assert run.length_m == pytest.approx(seg.length_m, abs=0.1)
            assert g.pass_index(np.array(run.target_seqs)).tolist() == [run.index] * len(
                run.target_seqs
            )
            assert g.pass_index(np.array([run.start_seq])).tolist() == [0]


def test_unmarked_missions_are_refused_rather_than_guessed():
    with pytest.raises(InvalidOption, match="--pass-markers"):
        mission_geometry(_mission(), PROJ.to_xy)
    g = mission_geometry(_mission(), PROJ.to_xy, require_passes=False)
    assert g.passes == () and g.marker == "none"


def test_cross_track_is_measured_from_the_leg_line():
    mission = _mission(pass_markers=True)
    g = mission_geometry(mission, PROJ.to_xy)
    run = g.passes[0]
    a, b = run.xy_m[0], run.xy_m[-1]
    u = (b - a) / np.linalg.norm(b - a)
    left = np.array([-u[1], u[0]])
    pts = np.array([a + 0.5 * (b - a) + 3.0 * left, a + 0.25 * (b - a) - 1.0 * left])
    track = FlownTrack(
        t_s=[0.0, 1.0],
        x_m=pts[:, 0],
        y_m=pts[:, 1],
        heading_rad=[0.0, 0.0],
        seq=[run.end_seq, run.end_seq],
        alt_m=[0.0, 0.0],
        completed=True,
        end_reason="test",
    )
    xtrack, legs = g.cross_track(track)
    assert xtrack == pytest.approx([3.0, -1.0], abs=1e-6)
    assert legs.max_m.tolist() == pytest.approx([3.0]) and legs.on_pass.tolist() == [True]
