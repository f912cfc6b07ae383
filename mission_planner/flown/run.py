"""What ``simulate`` and ``sitl_scripts/fly_mission.py`` share around a flight: the inputs
(lake, mission, vehicle, passes) before it, and the report and files after it."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from mission_planner.defaults import FLOWN_VEHICLES
from mission_planner.errors import InvalidOption
from mission_planner.fileio import OutputSet
from mission_planner.flown.legs import MissionGeometry, mission_geometry
from mission_planner.flown.outputs import FLOWN_FILES, flown_files
from mission_planner.flown.report import FlownReport, flown_report, format_report
from mission_planner.flown.track import FlownTrack
from mission_planner.geo import Area, load_area
from mission_planner.mission import Mission, read_mission

__all__ = ["FLOWN_VEHICLES", "FlownInputs", "finish_flight", "load_inputs", "reserve_outputs"]


@dataclass(frozen=True)
class FlownInputs:
    """A mission ready to fly and judge: the lake in metres, the mission, its passes."""

    area: Area
    mission: Mission
    geometry: MissionGeometry
    vehicle: str
    swath_width_m: float


def load_inputs(
    mission_path: str | os.PathLike[str],
    lake_path: str | os.PathLike[str],
    swath_width_m: float,
    vehicle: str | None = None,
) -> FlownInputs:
    """Read and check everything before any flying, so bad input fails in a second."""
    if not (math.isfinite(swath_width_m) and swath_width_m > 0):
        raise InvalidOption(f"--swath-width must be > 0 m, got {swath_width_m}")
    mission = read_mission(mission_path)
    own = mission.vehicle if mission.vehicle in FLOWN_VEHICLES else None
    if vehicle is not None and vehicle not in FLOWN_VEHICLES:
        raise InvalidOption(
            f"--vehicle must be one of {', '.join(FLOWN_VEHICLES)}, got {vehicle!r}"
        )
    if vehicle is not None and own is not None and vehicle != own:
        raise InvalidOption(
            f"{mission_path} was planned for a {own}; --vehicle {vehicle} contradicts it"
        )
    chosen = vehicle or own
    if chosen is None:
        raise InvalidOption(
            f"{mission_path} does not say which vehicle it is for ({mission.vehicle!r}); "
            f"pass --vehicle {' or '.join(FLOWN_VEHICLES)}"
        )
    area = load_area(lake_path)
    geometry = mission_geometry(mission, area.from_lonlat_xy)
    return FlownInputs(area, mission, geometry, chosen, swath_width_m)


def reserve_outputs(out_dir: str | None, overwrite: bool) -> OutputSet | None:
    """The output set for ``--out`` (None without it), refused now if it would overwrite."""
    if out_dir is None:
        return None
    outputs = OutputSet(out_dir, overwrite=overwrite)
    for name in FLOWN_FILES:
        outputs.add(name, b"")
    outputs.check_free()
    return outputs


def finish_flight(
    inputs: FlownInputs,
    track: FlownTrack,
    *,
    source: str,
    outputs: OutputSet | None,
    loss_threshold: float,
    as_json: bool,
) -> tuple[FlownReport, str, list[Path]]:
    """The report of a flight, its text (table or JSON) and the files written (if any)."""
    report = flown_report(
        inputs.geometry,
        track,
        inputs.area.polygon,
        inputs.swath_width_m,
        vehicle=inputs.vehicle,
        loss_threshold=loss_threshold,
    )
    if as_json:
        text = json.dumps({"flown_by": source, **report.to_dict()}, indent=1)
    else:
        text = format_report(report, source=source)
    written: list[Path] = []
    if outputs is not None:
        files = flown_files(
            inputs.area.polygon,
            inputs.geometry,
            track,
            report,
            inputs.area.to_lonlat,
            epsg=inputs.area.epsg,
        )
        for name, data in files.items():
            outputs.add(name, data)
        written = outputs.commit()
    return report, text, written
