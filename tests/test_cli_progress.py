"""plan's progress: one line per stage with its time; a stage whose work starts again (a lazy
round) is numbered instead of running backwards; a terminal gets one live line per stage."""

from __future__ import annotations

import io

import mission_planner.cli_progress as cli_progress
from mission_planner.cli_progress import StageReporter


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _feed(stream, monkeypatch, calls):
    clock = iter(range(100))  # 11 s between two readings: past the log's 10 s throttle
    monkeypatch.setattr(cli_progress.time, "monotonic", lambda: float(next(clock)) * 11.0)
    reporter = StageReporter(stream)
    for stage, fraction in calls:
        reporter(stage, fraction)


CALLS = [("geo", 1.0), ("solve", 0.5), ("solve", 0.9), ("solve", 0.2), ("solve", 1.0)]


def test_a_log_gets_a_line_per_stage_and_rounds_are_numbered(monkeypatch):
    log = io.StringIO()
    _feed(log, monkeypatch, CALLS)
    lines = log.getvalue().splitlines()
    assert lines[0].split() == ["geo", "done", "in", "11.0", "s"]
    assert "50 %" in lines[1] and "round" not in lines[1]
    assert "20 % (round 2)" in lines[3]  # not "20 %" after "90 %"
    assert lines[-1].split()[:2] == ["solve", "done"]
    assert "\r" not in log.getvalue()


def test_a_terminal_gets_one_live_line_per_stage(monkeypatch):
    tty = _Terminal()
    _feed(tty, monkeypatch, CALLS)
    text = tty.getvalue()
    assert text.count("\n") == 2  # geo done, solve done: the updates overwrite in place
    assert "\r\033[K" in text and "(round 2)" in text


def test_a_compile_is_said_once_and_a_cached_load_is_not():
    import numba

    log = io.StringIO()
    reporter = StageReporter(log)
    with reporter.compile_notice():
        add = numba.njit(lambda x: x + 1)  # not cached: compiles
        assert add(1) == 2 and add(1.5) == 2.5  # two compiles, one notice
    assert log.getvalue().count("numba is compiling its kernels") == 1
    quiet = io.StringIO()
    with StageReporter(quiet).compile_notice():
        assert add(2) == 3  # compiled already: nothing to say
    assert quiet.getvalue() == ""
