"""ArduPilot SITL as a child process: where it comes from, its command line, its lifetime.

The binary is started the way ArduPilot's ``sim_vehicle.py`` starts it (``--model``,
``--home LAT,LON,ALT,HEADING``, ``--speedup``, ``-w`` to wipe old parameters, ``--defaults``
with the model's parameter files where ``Tools/autotest/pysim/vehicleinfo.py`` names them:
``default_params/rover.parm`` and ``default_params/motorboat.parm`` for the motorboat,
``models/plane.parm`` for the plane), plus ``--serial0 udpclient:127.0.0.1:PORT`` so it sends
its MAVLink to us on loopback, and ``--serial1 none --serial2 none`` so it opens none of its
default TCP ports (5762, 5763 on every interface). No ``-S``: SITL 4.5+ ignores it ("Ignoring
stale command-line parameter"). SITL exits when the process that started it exits, so the
starter must stay alive while it flies; the process runs in a scratch folder (its eeprom.bin
and logs land there), is stopped on exit, and the folder is removed.
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import socket
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from mission_planner.errors import InvalidOption
from mission_planner.mission.types import Mission

__all__ = [
    "EXIT_NO_SITL",
    "HOW_TO_GET_SITL",
    "SITL_MODELS",
    "SitlModel",
    "SitlProcess",
    "default_params_for",
    "free_udp_port",
    "is_executable",
    "mission_home",
    "sitl_command",
]

EXIT_NO_SITL = 3


@dataclass(frozen=True)
class SitlModel:
    """A SITL frame: the vehicle profile it flies, its binary name and default parameter files
    (relative to ``Tools/autotest``, as ``vehicleinfo.py``'s ``default_params_filename``)."""

    vehicle: str
    binary: str
    defaults: tuple[str, ...]


SITL_MODELS: dict[str, SitlModel] = {
    "motorboat": SitlModel(
        "boat", "ardurover", ("default_params/rover.parm", "default_params/motorboat.parm")
    ),
    "plane": SitlModel("plane", "arduplane", ("models/plane.parm",)),
}

HOW_TO_GET_SITL = """\
No ArduPilot SITL binary to fly with. Pass --sitl PATH (ardurover with --model motorboat,
arduplane with --model plane) or --connection URL of a running vehicle (SITL, MAVProxy, a boat).
SITL is built from ArduPilot's sources (https://ardupilot.org/dev/docs/building-setup-linux.html):

    git clone --recurse-submodules https://github.com/ArduPilot/ardupilot.git
    cd ardupilot
    Tools/environment_install/install-prereqs-ubuntu.sh -y && . ~/.profile
    ./waf configure --board sitl
    ./waf rover    # build/sitl/bin/ardurover  (--model motorboat)
    ./waf plane    # build/sitl/bin/arduplane  (--model plane)

then: python sitl_scripts/fly_mission.py MISSION --lake LAKE --swath-width W \\
          --sitl ardupilot/build/sitl/bin/ardurover --model motorboat"""


def default_params_for(binary: Path, model: str) -> list[Path]:
    """The model's default parameter files in the ArduPilot tree the binary was built in.

    A binary at ``<tree>/build/sitl/bin/<name>`` finds them under ``<tree>/Tools/autotest``.
    """
    spec = SITL_MODELS[model]
    for tree in binary.resolve().parents:
        folder = tree / "Tools" / "autotest"
        if folder.is_dir():
            files = [folder / name for name in spec.defaults]
            missing = [str(f) for f in files if not f.is_file()]
            if missing:
                raise InvalidOption(f"SITL default parameters missing: {', '.join(missing)}")
            return files
    raise InvalidOption(
        f"cannot find Tools/autotest above {binary}; pass the model's parameter files with "
        f"--defaults ({', '.join(spec.defaults)} under ArduPilot's Tools/autotest)"
    )


def mission_home(mission: Mission) -> tuple[float, float, float, float]:
    """(lat, lon, alt AMSL, heading) for ``--home``: the mission's home, facing its first leg."""
    lat, lon = mission.home_lat_deg, mission.home_lon_deg
    heading = 0.0
    for it in mission.nav_items:
        dn = math.radians(it.x - lat)
        de = math.radians(it.y - lon) * math.cos(math.radians(lat))
        if math.hypot(dn, de) * 6_371_008.8 > 1.0:
            heading = math.degrees(math.atan2(de, dn)) % 360.0
            break
    return lat, lon, mission.home_alt_m, heading


def sitl_command(
    binary: Path,
    model: str,
    home: tuple[float, float, float, float],
    *,
    speedup: float,
    defaults: Sequence[Path],
    serial0: str,
) -> list[str]:
    """The SITL command line (see the module docstring)."""
    if model not in SITL_MODELS:
        raise InvalidOption(f"unknown SITL model {model!r}; choose one of {sorted(SITL_MODELS)}")
    if not (math.isfinite(speedup) and speedup > 0):
        raise InvalidOption(f"--speedup must be > 0, got {speedup}")
    lat, lon, alt, heading = home
    return [
        str(binary),
        "-w",
        "--model",
        model,
        "--home",
        f"{lat:.7f},{lon:.7f},{alt:.1f},{heading:.0f}",
        "--speedup",
        f"{speedup:g}",
        "--defaults",
        ",".join(str(p) for p in defaults),
        "--serial0",
        serial0,
        "--serial1",
        "none",
        "--serial2",
        "none",
    ]


def free_udp_port(host: str = "127.0.0.1") -> int:
    """A UDP port nobody uses right now (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


class SitlProcess:
    """A running SITL; use as a context manager so it is always stopped."""

    def __init__(self, command: Sequence[str]) -> None:
        self.command = list(command)
        self.workdir = Path(tempfile.mkdtemp(prefix="mission-planner-sitl-"))
        self.log_path = self.workdir / "sitl.log"
        self._final_tail: str | None = None
        self._log = open(self.log_path, "wb")  # noqa: SIM115 - closed in stop()
        try:
            self._proc = subprocess.Popen(
                self.command,
                cwd=self.workdir,
                stdin=subprocess.DEVNULL,
                stdout=self._log,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
        except OSError as err:
            self._log.close()
            shutil.rmtree(self.workdir, ignore_errors=True)
            raise InvalidOption(f"cannot start SITL {command[0]}: {err.strerror}") from None

    @property
    def alive(self) -> bool:
        return self._proc.poll() is None

    @property
    def returncode(self) -> int | None:
        return self._proc.poll()

    def log_tail(self, lines: int = 15) -> str:
        """The last lines SITL printed (for error messages; kept after ``stop``)."""
        if self._final_tail is not None:
            return "\n".join(self._final_tail.splitlines()[-lines:])
        with contextlib.suppress(OSError):
            self._log.flush()
            text = self.log_path.read_text(errors="replace")
            return "\n".join(text.splitlines()[-lines:])
        return ""

    def stop(self) -> None:
        """Terminate SITL (then kill it if it lingers) and remove its folder; idempotent."""
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait(timeout=5.0)
        if self._final_tail is None:
            self._final_tail = self.log_tail(200)
        if not self._log.closed:
            self._log.close()
        shutil.rmtree(self.workdir, ignore_errors=True)

    def __enter__(self) -> SitlProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def is_executable(path: Path) -> bool:
    """A file we may run."""
    return path.is_file() and os.access(path, os.X_OK)
