"""A fleet's per-vehicle solves on a Dask cluster (``plan --scheduler``): the same plan as on
this machine's processes, and the solves really ran on the cluster's workers."""

from __future__ import annotations

import json

import pytest

from mission_planner.cli import main
from tests.conftest import GEODATA

distributed = pytest.importorskip("dask.distributed")

SAMPLE = str(GEODATA / "sample_lake.geojson")
FLEET = [
    "--swath-width", "60", "--turn-radius", "25", "--vehicle", "plane", "--vehicles", "2",
    "--clustering", "area", "--iterations", "200", "--seed", "3",
]  # fmt: skip


def test_area_clustering_solves_each_vehicle_on_the_cluster_with_the_same_result(tmp_path):
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        argv = ["plan", SAMPLE, *FLEET, "--scheduler", cluster.scheduler_address]
        assert main([*argv, "--out", str(tmp_path / "dask")]) == 0
        assert "solve_group" in cluster.scheduler.task_prefixes  # the bands' solves ran there
    assert main(["plan", SAMPLE, *FLEET, "--out", str(tmp_path / "local")]) == 0
    on_dask, local = (
        json.loads((tmp_path / name / "path.geojson").read_text()) for name in ("dask", "local")
    )
    assert on_dask == local
    summary = json.loads((tmp_path / "dask" / "plan.json").read_text())["summary"]
    assert summary["vehicles"] == 2


def test_an_unreachable_scheduler_is_a_clear_error_and_nothing_is_written(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["plan", SAMPLE, *FLEET, "--scheduler", "tcp://127.0.0.1:9", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "cannot reach the Dask scheduler tcp://127.0.0.1:9" in err
    assert not out.exists() or not any(out.iterdir())


def test_a_scheduler_for_one_vehicle_is_refused(tmp_path, capsys):
    argv = ["plan", SAMPLE, "--swath-width", "60", "--turn-radius", "25", "--vehicle", "plane"]
    assert main([*argv, "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--scheduler solves a fleet's parts: give --vehicles 2 or more" in err
