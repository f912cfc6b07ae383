"""``plan``'s progress on stderr: one live line per stage on a terminal, one line per stage in
a log, with the stage's time; a stage whose share starts again (a lazy round re-solving, the
next part of a fleet) is numbered rather than shown running backwards; and, once, that numba
is compiling its kernels when it is (a first run: its stages are a minute or two slower)."""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Iterator
from typing import Any, TextIO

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

    @contextlib.contextmanager
    def compile_notice(self) -> Iterator[None]:
        """Say once, while this context is open, that numba has started compiling (numba's
        event API: ``numba:compile`` fires on a compile, not on a load from the cache)."""
        from numba.core import event

        reporter = self

        class SayOnce(event.Listener):
            said = False

            def on_start(self, _event: Any) -> None:
                if not self.said:
                    self.said = True
                    reporter._write(
                        "  (first run: numba is compiling its kernels into __pycache__, about "
                        "1.5 min once; later runs load them)",
                        end=True,
                    )

            def on_end(self, _event: Any) -> None:
                pass

        listener = SayOnce()
        event.register("numba:compile", listener)
        try:
            yield
        finally:
            event.unregister("numba:compile", listener)

    def _write(self, text: str, *, end: bool = False) -> None:
        if self.live:
            self.stream.write("\r\033[K" + text + ("\n" if end else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
