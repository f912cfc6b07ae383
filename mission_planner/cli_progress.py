"""``plan``'s progress on stderr: one live line per stage on a terminal, one line per stage in
a log, with the stage's time; a stage whose share starts again (a lazy round re-solving, the
next part of a fleet) is numbered rather than shown running backwards."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["StageReporter"]

#: Seconds between two updates of a running stage: on a terminal, and in a log.
_LIVE_EVERY_S = 0.2
_LOG_EVERY_S = 10.0


class StageReporter:
    """The ``progress(stage, fraction)`` callback of :func:`mission_planner.planner.plan`."""

    def __init__(self, stream: TextIO | None = None) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.live = bool(getattr(self.stream, "isatty", lambda: False)())
        self._stage: str | None = None
        self._start = self._last = time.monotonic()
        self._fraction = 0.0
        self._round = 1

    def __call__(self, stage: str, fraction: float) -> None:
        now = time.monotonic()
        if stage != self._stage:
            self._stage, self._start, self._fraction, self._round = stage, self._last, 0.0, 1
        if fraction >= 1.0:
            self._write(f"  {stage:<12} done in {now - self._start:.1f} s", end=True)
            self._stage, self._last = None, now
            return
        if fraction + 1e-9 < self._fraction:  # the stage's work began again
            self._round += 1
        self._fraction = fraction
        if now - self._last >= (_LIVE_EVERY_S if self.live else _LOG_EVERY_S):
            self._last = now
            part = f" (round {self._round})" if self._round > 1 else ""
            self._write(f"  {stage:<12} {100 * fraction:3.0f} %{part}, {now - self._start:.0f} s")

    def _write(self, text: str, *, end: bool = False) -> None:
        if self.live:
            self.stream.write("\r\033[K" + text + ("\n" if end else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
