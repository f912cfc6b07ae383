"""Where independent per-vehicle solves run: in this process, or in a pool of processes.

The multi-vehicle planners only ever call ``executor.map(fn, items)`` with a module-level
``fn`` and picklable items, and use the results in item order. Anything with that method
(a cluster client, a job queue) can stand in without touching the planners.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from types import TracebackType
from typing import Protocol, TypeVar

from mission_planner.coverage.solvers import native
from mission_planner.errors import InvalidOption

__all__ = ["Executor", "ProcessExecutor", "SerialExecutor", "default_executor"]

T = TypeVar("T")
R = TypeVar("R")


class Executor(Protocol):
    """Runs ``fn`` on every item, possibly elsewhere; returns the results in item order."""

    def map(self, fn: Callable[[T], R], items: Iterable[T]) -> list[R]: ...


class SerialExecutor:
    """One item after the other in this process: no start-up cost, easiest to debug."""

    def map(self, fn: Callable[[T], R], items: Iterable[T]) -> list[R]:
        return [fn(item) for item in items]


class ProcessExecutor:
    """Items spread over worker processes (the GTSP solvers hold the GIL, threads would not help).

    Used as a context manager the pool is started once and reused by every ``map`` inside the
    block; otherwise each ``map`` starts and stops its own pool. ``start_method`` defaults to
    "spawn": forking a process that already runs solver or BLAS threads can deadlock. A single
    item runs in this process, since a pool would only add its start-up time.
    """

    def __init__(self, max_workers: int | None = None, start_method: str = "spawn") -> None:
        if max_workers is not None and max_workers < 1:
            raise InvalidOption(
                f"max_workers must be >= 1 (or None: one per CPU), got {max_workers}"
            )
        if start_method not in mp.get_all_start_methods():
            raise InvalidOption(
                f"start_method {start_method!r} is not available here; choose one of "
                f"{', '.join(mp.get_all_start_methods())}"
            )
        self.max_workers = max_workers or os.cpu_count() or 1
        self.start_method = start_method
        self._pool: ProcessPoolExecutor | None = None

    def _new_pool(self, workers: int) -> ProcessPoolExecutor:
        context = mp.get_context(self.start_method)
        return ProcessPoolExecutor(workers, mp_context=context, initializer=_one_core_each)

    def __enter__(self) -> ProcessExecutor:
        if self._pool is None:
            self._pool = self._new_pool(self.max_workers)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=exc is not None)
            self._pool = None

    def map(self, fn: Callable[[T], R], items: Iterable[T]) -> list[R]:
        work = list(items)
        if len(work) <= 1:
            return [fn(item) for item in work]
        if self._pool is not None:
            return list(self._pool.map(fn, work))
        with self._new_pool(min(self.max_workers, len(work))) as pool:
            return list(pool.map(fn, work))


def _one_core_each() -> None:
    """In a pool worker: one solver walk at a time, as the other workers use the other cores."""
    native.use_cores(1)


def default_executor() -> Executor:
    """Processes when this machine has more than one CPU, else the serial executor."""
    return ProcessExecutor() if (os.cpu_count() or 1) > 1 else SerialExecutor()
