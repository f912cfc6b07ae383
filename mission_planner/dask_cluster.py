"""Dask, the distributed engine of ``batch`` and of a fleet's per-vehicle solves.

``dask_client`` connects to a running scheduler (``tcp://HOST:PORT``: its workers need
mission-planner installed), or starts a local cluster of processes that it owns and closes
with the client. ``fleet_executor`` is that client as a ``concurrent.futures`` executor, which
is all that route and area clustering need to solve each vehicle's part on the cluster.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from concurrent.futures import Executor
from typing import Any

from mission_planner.errors import InvalidOption

__all__ = ["dask_client", "fleet_executor"]


@contextlib.contextmanager
def dask_client(scheduler: str | None, workers: int, needed_by: str) -> Iterator[Any]:
    """A Dask client of ``scheduler``, or of a local cluster of ``workers`` processes."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise InvalidOption(
            f"{needed_by} runs on Dask: pip install 'mission-planner[batch]'"
        ) from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise InvalidOption(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None
        with client:
            yield client
        return
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with cluster, Client(cluster) as client:
        yield client


@contextlib.contextmanager
def fleet_executor(scheduler: str | None) -> Iterator[Executor | None]:
    """The executor a fleet's per-vehicle solves go to: ``scheduler``'s workers, or None
    (this machine's processes, the default)."""
    if scheduler is None:
        yield None
        return
    with dask_client(scheduler, 0, "--scheduler") as client:
        yield client.get_executor()
