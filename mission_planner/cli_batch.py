"""``mission-planner batch``: many lakes and settings planned at once on Dask, one folder a run.

Every combination of the lakes and the comma-separated settings is one run: ``plan`` in its
own process (``python -m mission_planner.cli plan ...``), so a run that fails, runs out of
memory or crashes is that run's row with its error, never the batch's end. A run writes into
a hidden folder that is renamed into place only when ``plan`` succeeded (all or nothing),
so ``--resume`` skips every run whose folder is there. Runs go to a Dask local cluster of
``--workers`` processes, or to a running scheduler (``--scheduler tcp://HOST:PORT``: its
workers need mission-planner installed and the lakes and ``--out`` at the same paths).
``summary.csv`` has one row per run, ``summary.png`` compares them.
"""

from __future__ import annotations

import argparse
import csv
import io
import itertools
import json
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mission_planner.dask_cluster import dask_client
from mission_planner.errors import InvalidOption

__all__ = ["add_batch_command"]

#: The plan options a batch may vary (comma-separated values), with their types.
GRID_OPTIONS = {
    "swath_width": float,
    "turn_radius": float,
    "vehicle": str,
    "speed": float,
    "endurance": float,
}
#: summary.csv's columns, in order.
COLUMNS = (
    "run",
    "lake",
    *GRID_OPTIONS,
    "status",
    "error",
    "total_length_km",
    "time_h",
    "coverage",
    "sorties",
    "plan_s",
    "folder",
)


@dataclass(frozen=True)
class Run:
    """One lake at one combination of settings, and the folder it is written to."""

    lake: Path
    settings: dict[str, Any]

    @property
    def name(self) -> str:
        parts = [self.lake.stem]
        for key, value in self.settings.items():
            if value is not None:
                parts.append(
                    f"{key.split('_')[0][:5]}{_text(value)}"
                    if isinstance(value, float)
                    else _text(value)
                )
        return "_".join(parts)

    def plan_argv(self, out: Path, extra: list[str]) -> list[str]:
        argv = ["plan", str(self.lake), "--out", str(out), "--quiet", "--json"]
        for key, value in self.settings.items():
            if value is not None:
                argv += [_flag(key), _text(value)]
        return argv + extra


def _flag(key: str) -> str:
    """The ``plan`` option of a setting's name: ``swath_width`` is ``--swath-width``."""
    return "--" + key.replace("_", "-")


def _text(value: Any) -> str:
    """A setting's value as ``plan`` reads it and a run's folder name shows it (60, not 60.0)."""
    return f"{value:g}" if isinstance(value, float) else str(value)


def add_batch_command(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "batch",
        help="plan many lakes and settings at once on Dask, one folder per run",
        description="Every combination of LAKES and the comma-separated settings, each into "
        "its own folder under --out; summary.csv and summary.png compare them.",
    )
    p.add_argument("lakes", nargs="+", help="lake outlines (any file `plan` reads)")
    p.add_argument("--out", required=True, help="folder of the runs (created)")
    for key in GRID_OPTIONS:
        flag = _flag(key)
        p.add_argument(flag, default=None, metavar="V[,V...]", help=f"{flag} of `plan`, or a list")
    p.add_argument("--time-limit", type=float, default=None, help="each run's --time-limit, s")
    p.add_argument("--iterations", type=int, default=None, help="each run's --iterations")
    p.add_argument("--seed", type=int, default=None, help="each run's --seed")
    p.add_argument("--workers", type=int, default=2, help="local Dask workers (default 2)")
    p.add_argument(
        "--scheduler", default=None, metavar="tcp://HOST:PORT", help="a running Dask scheduler"
    )
    p.add_argument("--resume", action="store_true", help="skip the runs already written")
    p.add_argument(
        "--run-timeout", type=float, default=None, metavar="S", help="give a run up after S seconds"
    )
    p.set_defaults(func=_run_batch)


def _run_batch(args: argparse.Namespace) -> int:
    runs = _runs(args)
    out = Path(args.out)
    done = [r for r in runs if (out / r.name / "plan.json").is_file()]
    alien = [r.name for r in runs if (out / r.name).exists() and r not in done]
    if alien:
        raise InvalidOption(
            f"{out / alien[0]} is there but is no finished run of this batch: move it away "
            "(a batch never writes over what it did not write)"
        )
    if done and not args.resume:
        raise InvalidOption(
            f"{out} already holds {len(done)} of these runs (e.g. {done[0].name}): pass --resume "
            "to skip them, or choose another --out"
        )
    if args.workers < 1:
        raise InvalidOption(f"--workers must be >= 1, got {args.workers}")
    out.mkdir(parents=True, exist_ok=True)
    extra = _scalar_options(args)
    todo = [r for r in runs if r not in done]
    print(f"batch: {len(runs)} runs, {len(done)} already written, {len(todo)} to plan", flush=True)
    rows = {r.name: _row_of(r, out / r.name, "done", "", None) for r in done}
    t0 = time.perf_counter()
    with dask_client(args.scheduler, args.workers, "batch") as client:
        futures = [
            client.submit(
                _plan_one, r, str(out), extra, args.run_timeout, key=f"run-{r.name}", pure=False
            )
            for r in todo
        ]
        from dask.distributed import as_completed

        for k, future in enumerate(as_completed(futures), start=1):
            row = future.result()
            rows[row["run"]] = row
            print(
                f"[{k}/{len(todo)}] {_progress_text(row)}; {time.perf_counter() - t0:.0f} s in all",
                flush=True,
            )
    ordered = [rows[r.name] for r in runs]
    (out / "summary.csv").write_text(_csv_text(ordered))
    (out / "summary.png").write_bytes(_plot(ordered))
    failed = sum(row["status"] == "error" for row in ordered)
    ok = len(runs) - failed
    print(f"wrote {out / 'summary.csv'} and {out / 'summary.png'}: {ok} ok, {failed} failed")
    return 0 if failed == 0 else 1


def _runs(args: argparse.Namespace) -> list[Run]:
    lakes = [Path(lake) for lake in args.lakes]
    for lake in lakes:
        if not lake.exists():
            raise InvalidOption(f"{lake}: no such file")
    values = {key: _values(key, kind, getattr(args, key)) for key, kind in GRID_OPTIONS.items()}
    runs = [
        Run(lake, dict(zip(values, combo, strict=True)))
        for lake in lakes
        for combo in itertools.product(*values.values())
    ]
    names = [r.name for r in runs]
    if len(set(names)) != len(names):
        raise InvalidOption("two lakes of the same file name: their run folders would clash")
    return runs


def _values(key: str, kind: type, text: str | None) -> list[Any]:
    if text is None:
        return [None]
    try:
        return [kind(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidOption(f"{_flag(key)} {text!r}: expected comma-separated values") from None


def _scalar_options(args: argparse.Namespace) -> list[str]:
    out: list[str] = []
    for key in ("time_limit", "iterations", "seed"):
        value = getattr(args, key)
        if value is not None:
            out += [_flag(key), str(value)]
    return out


def _plan_one(run: Run, out_root: str, extra: list[str], timeout_s: float | None) -> dict[str, Any]:
    """Plan ``run`` in a fresh process into a hidden folder, renamed into place on success."""
    final = Path(out_root) / run.name
    partial = Path(out_root) / f".partial-{run.name}"
    shutil.rmtree(partial, ignore_errors=True)
    t0 = time.perf_counter()
    try:
        done = subprocess.run(
            [sys.executable, "-m", "mission_planner.cli", *run.plan_argv(partial, extra)],
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )
    except subprocess.TimeoutExpired:
        shutil.rmtree(partial, ignore_errors=True)
        return _row_of(
            run, final, "error", f"gave up after {timeout_s:g} s", time.perf_counter() - t0
        )
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        shutil.rmtree(partial, ignore_errors=True)
        lines = [line for line in done.stderr.strip().splitlines() if line.strip()]
        error = lines[-1] if lines else f"exit code {done.returncode}"
        return _row_of(run, final, "error", error.removeprefix("mission-planner: error: "), seconds)
    partial.rename(final)  # the batch refused to start where `final` was there already
    return _row_of(run, final, "ok", "", seconds)


def _row_of(
    run: Run, folder: Path, status: str, error: str, seconds: float | None
) -> dict[str, Any]:
    row: dict[str, Any] = {"run": run.name, "lake": run.lake.stem, **run.settings}
    written = "" if status == "error" else str(folder)
    row |= {"status": status, "error": error, "plan_s": seconds, "folder": written}
    if status != "error":
        summary = json.loads((folder / "plan.json").read_text())["summary"]
        campaign = summary.get("campaign")
        length = campaign["length_m"] if campaign else summary["total_length_m"]
        row |= {
            "total_length_km": length / 1000.0,
            "time_h": (campaign["duration_s"] if campaign else summary["estimated_time_s"])
            / 3600.0,
            "coverage": summary["coverage_fraction"],
            "sorties": len(campaign["sorties"]) if campaign else 1,
        }
    return row


def _progress_text(row: dict[str, Any]) -> str:
    if row["status"] == "error":
        return f"{row['run']}: failed: {row['error']}"
    return (
        f"{row['run']}: {row['total_length_km']:.1f} km, {row['time_h']:.1f} h, "
        f"{row['sorties']} sorties, {100 * row['coverage']:.2f} % covered, {row['plan_s']:.0f} s"
    )


def _csv_text(rows: list[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if row.get(k) is None else row[k]) for k in COLUMNS})
    return buffer.getvalue()


def _plot(rows: list[dict[str, Any]]) -> bytes:
    """Each run's length (bars, by lake) and planning time (dots), failed runs marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(6.0, 0.5 * len(rows) + 2), 4.5))
    lakes = sorted({r["lake"] for r in rows})
    colours = {lake: plt.get_cmap("tab10")(i % 10) for i, lake in enumerate(lakes)}
    x = range(len(rows))
    ok = [r["status"] != "error" for r in rows]
    ax.bar(
        x,
        [r.get("total_length_km") or 0.0 for r in rows],
        color=[colours[r["lake"]] for r in rows],
    )
    for k, good in enumerate(ok):
        if not good:
            ax.text(k, 0, "failed", rotation=90, ha="center", va="bottom", fontsize=7)
    ax.set_xticks(list(x), [r["run"] for r in rows], rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("campaign length, km")
    times = ax.twinx()
    times.plot(list(x), [r.get("plan_s") or 0.0 for r in rows], "k.", label="planning time")
    times.set_ylabel("planning time, s")
    from matplotlib.patches import Patch

    handles = [Patch(color=colours[lake], label=lake) for lake in lakes]
    ax.legend(handles=handles, fontsize=7, loc="upper left")
    fig.tight_layout()
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=120)
    plt.close(fig)
    return out.getvalue()
