"""``mission-planner batch`` on a Dask local cluster of 2 workers: every combination planned
into its own folder, a failing lake is its row and the batch goes on, --resume skips what is
written, and nothing a user had is overwritten."""

from __future__ import annotations

import csv
import json

import pytest

from mission_planner.cli import main
from tests.conftest import GEODATA

pytest.importorskip("dask.distributed")

SAMPLE = GEODATA / "sample_lake.geojson"
BOWTIE = {
    "type": "Polygon",
    "coordinates": [
        [[-81.4, 34.1], [-81.39, 34.11], [-81.39, 34.1], [-81.4, 34.11], [-81.4, 34.1]]
    ],
}
SETTINGS = ["--swath-width", "60,120", "--turn-radius", "25", "--vehicle", "plane"]


def _rows(out):
    with open(out / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_a_batch_plans_every_combination_and_resumes(tmp_path, capsys):
    bowtie = tmp_path / "bowtie.geojson"
    bowtie.write_text(json.dumps(BOWTIE))
    out = tmp_path / "runs"
    argv = ["batch", str(SAMPLE), str(bowtie), *SETTINGS, "--iterations", "200", "--out", str(out)]
    assert main([*argv, "--workers", "2"]) == 1  # two runs failed: said by the exit code
    text = capsys.readouterr().out
    assert "[4/4]" in text and "2 ok, 2 failed" in text
    rows = {r["run"]: r for r in _rows(out)}
    assert set(rows) == {
        "sample_lake_swath60_turn25_plane",
        "sample_lake_swath120_turn25_plane",
        "bowtie_swath60_turn25_plane",
        "bowtie_swath120_turn25_plane",
    }
    for name, row in rows.items():
        if name.startswith("bowtie"):
            assert row["status"] == "error" and "self-intersection" in row["error"]
            assert not (out / name).exists() and row["folder"] == ""
        else:
            assert row["status"] == "ok" and row["error"] == ""
            plan = json.loads((out / name / "plan.json").read_text())
            assert float(row["swath_width"]) == plan["parameters"]["swath_width_m"]
            summary = plan["summary"]
            total = summary.get("campaign", {}).get("length_m", summary["total_length_m"])
            assert float(row["total_length_km"]) == pytest.approx(total / 1000)
            assert (out / name / "plan.html").is_file()
    assert float(rows["sample_lake_swath120_turn25_plane"]["total_length_km"]) < float(
        rows["sample_lake_swath60_turn25_plane"]["total_length_km"]
    )
    assert (out / "summary.png").read_bytes()[:4] == b"\x89PNG"
    assert not [p for p in out.iterdir() if p.name.startswith(".partial")]

    # again without --resume: refused before any work, nothing touched
    stamp = (out / "sample_lake_swath60_turn25_plane" / "plan.json").stat().st_mtime_ns
    assert main([*argv, "--workers", "1"]) == 2
    assert "--resume" in capsys.readouterr().err
    # with it: the two written runs are kept as they are, the failed ones tried again
    assert main([*argv, "--workers", "1", "--resume"]) == 1
    text = capsys.readouterr().out
    assert "4 runs, 2 already written, 2 to plan" in text
    assert (out / "sample_lake_swath60_turn25_plane" / "plan.json").stat().st_mtime_ns == stamp
    assert len(_rows(out)) == 4


def test_bad_batch_options_exit_2(tmp_path, capsys):
    out = tmp_path / "runs"
    assert main(["batch", str(SAMPLE), "--swath-width", "60,x", "--out", str(out)]) == 2
    assert "comma-separated" in capsys.readouterr().err
    assert main(["batch", str(tmp_path / "none.geojson"), "--out", str(out)]) == 2
    assert "no such file" in capsys.readouterr().err
    assert not out.exists()


def test_a_folder_of_a_run_s_name_that_the_batch_did_not_write_is_refused(tmp_path, capsys):
    out = tmp_path / "runs"
    mine = out / "sample_lake_swath60_turn25_plane"
    mine.mkdir(parents=True)
    (mine / "notes.txt").write_text("mine")
    argv = ["batch", str(SAMPLE), *SETTINGS, "--out", str(out), "--resume"]
    assert main(argv) == 2
    assert "no finished run of this batch" in capsys.readouterr().err
    assert (mine / "notes.txt").read_text() == "mine"
