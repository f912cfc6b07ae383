"""A plane's lead-in: each pass entered on a straight before it, only that straight's start
written, the turn before it left to ArduPlane; fewer items, and coverage as flown (simulated
ArduPlane) no lower than with every turn written as waypoints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mission_planner.cli import main
from mission_planner.coverage.graph import _pose_arrays, entry_exit_arrays
from mission_planner.coverage.types import COVERAGE, Pass, Straight
from mission_planner.flown import flown_report, mission_geometry
from mission_planner.mission import MavCmd, build_mission, get_profile
from mission_planner.mission.build import track_points
from mission_planner.mission.profiles import plane_lead_in_m
from mission_planner.output.plan_json import segment_from_json, segment_to_json
from mission_planner.planner import plan
from mission_planner.sim.vehicle import SimParams, simulate
from tests.conftest import GEODATA

SAMPLE = GEODATA / "sample_lake.geojson"
RADIUS = 50.0


def test_a_lead_in_starts_on_the_pass_line_before_either_end_and_is_not_coverage():
    p = Pass(0, 0, (0.0, 0.0), (300.0, 400.0), 60.0, lead_in_m=100.0)
    up, down = p.entry(False), p.entry(True)
    assert (up.x_m, up.y_m) == pytest.approx((-60.0, -80.0))
    assert (down.x_m, down.y_m) == pytest.approx((360.0, 480.0))
    for reverse in (False, True):
        lead, cover = p.segments(reverse)
        assert lead.lead_in and lead.kind != COVERAGE and lead.length_m == 100.0
        assert cover.kind == COVERAGE and cover.length_m == pytest.approx(500.0)
        assert (lead.end.x_m, lead.end.y_m) == pytest.approx((cover.start.x_m, cover.start.y_m))
    assert p.exit(False).x_m == 300.0 and p.length_m == pytest.approx(500.0)
    passes = [p, Pass(1, 0, (60.0, 0.0), (60.0, 250.0), 60.0, lead_in_m=30.0)]
    fast, slow = entry_exit_arrays(passes), _pose_arrays(passes)  # what the solver weighs
    for a, b in zip(fast, slow, strict=True):
        assert np.allclose(a[:, :2], b[:, :2])
        assert np.allclose(np.cos(a[:, 2]), np.cos(b[:, 2]))
    with pytest.raises(ValueError, match="lead-in"):
        Pass(2, 0, (0.0, 0.0), (1.0, 0.0), 60.0, lead_in_m=-1.0)


def test_plan_json_keeps_which_straights_are_lead_ins():
    seg = Straight(Pass(0, 0, (0.0, 0.0), (0.0, 9.0), 5.0).entry(False), 12.0, lead_in=True)
    assert segment_from_json(segment_to_json(seg)) == seg
    plain = Straight(seg.start, 12.0)
    assert "lead_in" not in segment_to_json(plain)
    assert segment_from_json(segment_to_json(plain)) == plain


@pytest.fixture(scope="module")
def planes():
    """The sample lake planned for a plane with the lead-in and without."""
    lead = plane_lead_in_m(18.0)
    options = {"swath_width": 60.0, "turn_radius": RADIUS, "vehicle": "plane", "iterations": 200}
    return lead, plan(SAMPLE, lead_in_m=lead, **options), plan(SAMPLE, **options)


def test_each_turn_is_written_as_the_lead_in_s_start_only(planes):
    lead, with_lead, _ = planes
    points = track_points(with_lead.path, 1.0)
    passes = len(with_lead.passes)
    starts = [i for i in range(len(points)) if points.starts_pass(i)]
    assert len(starts) == passes
    for i in starts:
        ends_before = points.ends_pass(i - 2) or i == 2  # pass end (or the start), then lead-in
        assert ends_before, f"vertex {i}: a turn between passes left more than the lead-in"
        assert np.hypot(*(points.xy_m[i] - points.xy_m[i - 1])) == pytest.approx(lead, abs=1e-6)
        ahead = points.xy_m[i + 1] - points.xy_m[i]  # the pass, on the lead-in's line
        back = points.xy_m[i] - points.xy_m[i - 1]
        cross = ahead[0] * back[1] - ahead[1] * back[0]
        assert abs(cross) <= 1e-6 * np.hypot(*ahead) * np.hypot(*back)
    last_end = max(i for i in range(len(points)) if points.ends_pass(i))
    assert last_end <= 3 * passes  # the start, then a lead-in, pass start and end a pass


def test_the_lead_in_mission_has_a_third_of_the_items_and_flies_no_worse(planes):
    _, with_lead, sampled = planes
    profile = get_profile("plane", turn_radius_m=RADIUS)
    params = SimParams.for_vehicle("plane", turn_radius_m=RADIUS, wp_radius_m=10.0)
    flown = {}
    for name, result in (("lead-in", with_lead), ("sampled", sampled)):
        area = result.area
        start = result.tours[0].start
        lon, lat = area.to_lonlat(np.array([start.x_m]), np.array([start.y_m]))
        mission = build_mission(
            result.path,
            area.to_lonlat,
            profile,
            home_lonlat=(float(lon[0]), float(lat[0])),
            arc_tolerance_m=1.0,
            pass_markers=True,
            max_items=65535,
        )
        sim = simulate(mission, params, area.from_lonlat_xy)
        geometry = mission_geometry(mission, area.from_lonlat_xy)
        report = flown_report(geometry, sim.track, area.polygon, 60.0, vehicle="plane")
        assert report.completed
        items = sum(1 for it in mission.items if it.command != MavCmd.JUMP_TAG)
        flown[name] = (items, report.achieved_coverage)
    assert flown["lead-in"][0] <= 0.45 * flown["sampled"][0]
    assert flown["lead-in"][1] >= flown["sampled"][1]
    assert with_lead.summary.coverage_fraction == pytest.approx(1.0)  # the path still covers


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--vehicle", "boat", "--lead-in", "auto"], "--lead-in is for planes"),
        (["--vehicle", "boat", "--lead-in", "50"], "--lead-in is for a plane"),
        (["--vehicle", "plane", "--lead-in", "-5"], "--lead-in must be >= 0"),
    ],
)
def test_a_lead_in_where_it_cannot_apply_is_refused(tmp_path, capsys, extra, message):
    out = tmp_path / "o"
    argv = ["plan", str(SAMPLE), "--swath-width", "60", "--turn-radius", "30", *extra]
    assert main([*argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_plane_lead_in_is_one_and_a_half_l1_distances():
    assert plane_lead_in_m(18.0) == pytest.approx(1.5 * 0.75 * 17.0 * 18.0 / math.pi)


def test_a_campaign_s_figures_count_lead_ins_as_the_mission_writes_them(planes):
    """The split's figures (items and metres a step) agree with the track written, so plane
    sorties with lead-ins are cut on what they are."""
    from mission_planner.campaign.ways import step_figures

    _, with_lead, _ = planes
    steps = with_lead.tours[0].steps
    fig = step_figures(steps, with_lead.passes, RADIUS, None, 1.0, 0)
    points = track_points(with_lead.path, 1.0)
    first = next(i for i in range(len(points)) if points.starts_pass(i)) - 1  # its lead-in
    last = max(i for i in range(len(points)) if points.ends_pass(i))
    assert int(fig.pass_items.sum() + fig.link_items[1:].sum()) == last - first
    segments = with_lead.path.segments
    way_out = 0.0  # everything before the first lead-in
    for seg in segments:
        if isinstance(seg, Straight) and seg.lead_in:
            break
        way_out += seg.length_m
    way_home = 0.0  # everything after the last coverage
    for seg in reversed(segments):
        if seg.kind == COVERAGE:
            break
        way_home += seg.length_m
    estimated = fig.coverage_m.sum() + fig.link_m[1:].sum() + fig.leads_m[0]
    assert estimated == pytest.approx(with_lead.path.length_m - way_out - way_home, rel=1e-6)
