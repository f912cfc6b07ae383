"""plan.html in a real browser: headless Chromium loads each page offline, and this counts what
it drew (one path per mission track, the direction arrows, the fence rings), collects the
page's console errors and keeps a screenshot.

    python bench/html_map.py [--lakes sample_lake,lake_monticello_sc] [--vehicle boat]
                             [--chromium /usr/bin/chromium] [--name html_map]

Needs Debian's ``chromium`` (``apt-get install chromium``); without it, says so and exits 3.
Per lake: ``mission-planner plan`` at 60 m swath and 25 m turns with default options (a fresh
process), then Chromium's DOM after 5 s of virtual time and a 1400x1000 screenshot
(bench/results/<name>_<lake>.png). Writes bench/results/<name>.json/.md.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import RESULTS, SHARED_GEODATA, print_table, write_results

ROOT = Path(__file__).resolve().parents[1]
_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=5000"]


def _lake_path(lake: str) -> Path:
    return (
        ROOT / "geodata" / "sample_lake.geojson"
        if lake == "sample_lake"
        else (SHARED_GEODATA / f"{lake}.geojson")
    )


def _one(lake: str, vehicle: str, chromium: str, name: str) -> dict:
    out = Path(tempfile.mkdtemp()) / "plan"
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "mission_planner.cli", "plan", str(_lake_path(lake)),
         "--swath-width", "60", "--turn-radius", "25", "--vehicle", vehicle, "--quiet",
         "--out", str(out)],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    plan_s = time.perf_counter() - t0
    page = out / "plan.html"
    data = json.loads(
        re.search(r'id="plan-data">(.*?)</script>', page.read_text(), re.S).group(1)  # type: ignore[union-attr]
    )
    url = page.resolve().as_uri()
    t1 = time.perf_counter()
    dom = subprocess.run(
        [chromium, *_FLAGS, "--enable-logging=stderr", "--v=0", "--dump-dom", url],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    render_s = time.perf_counter() - t1
    console = [line for line in dom.stderr.splitlines() if ":CONSOLE" in line]
    shot = RESULTS / f"{name}_{lake}.png"
    subprocess.run(
        [chromium, *_FLAGS, "--hide-scrollbars", "--window-size=1400,1000",
         f"--screenshot={shot}", url],
        capture_output=True, timeout=120,
    )  # fmt: skip
    tracks_drawn = len(re.findall(r'<path[^>]*class="plan-track', dom.stdout))  # SVG paths
    return {
        "lake": lake,
        "vehicle": vehicle,
        "missions": len(data["tracks"]),
        "tracks_drawn": tracks_drawn,
        "arrows": sum(len(t["arrows"]) for t in data["tracks"]),
        "arrows_drawn": len(
            re.findall(r'<div[^>]*class="leaflet-marker-icon plan-arrow', dom.stdout)
        ),
        "fence_rings": len(data["fences"]),
        "console_messages": len(console),
        "console_first": console[0] if console else "",
        "ok": tracks_drawn == len(data["tracks"]) and not console,
        "page_mb": page.stat().st_size / 1e6,
        "plan_s": plan_s,
        "render_s": render_s,
        "screenshot": str(shot.relative_to(ROOT)),
    }


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lakes", default="sample_lake,lake_monticello_sc")
    ap.add_argument("--vehicle", default="boat")
    ap.add_argument("--chromium", default=shutil.which("chromium") or "")
    ap.add_argument("--name", default="html_map")
    args = ap.parse_args()
    if not args.chromium:
        print("needs Chromium: apt-get install chromium (or --chromium PATH)", file=sys.stderr)
        return 3
    RESULTS.mkdir(parents=True, exist_ok=True)
    rows = []
    for lake in args.lakes.split(","):
        row = _one(lake, args.vehicle, args.chromium, args.name)
        print(row, flush=True)
        rows.append(row)
    table = print_table(
        rows,
        [
            ("lake", "lake", ""),
            ("vehicle", "vehicle", ""),
            ("missions", "missions", ""),
            ("tracks_drawn", "tracks drawn", ""),
            ("arrows", "arrows", ""),
            ("arrows_drawn", "arrows drawn", ""),
            ("fence_rings", "fence rings", ""),
            ("console_messages", "console messages", ""),
            ("ok", "ok", ""),
            ("page_mb", "page MB", ".2f"),
            ("plan_s", "plan s", ".1f"),
            ("render_s", "browser s", ".1f"),
        ],
    )
    write_results(args.name, rows, table)
    return 0 if all(r["ok"] for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
