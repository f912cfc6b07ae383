"""Python's cyclic garbage collector, kept from rescanning a plan's long-lived objects.

A boat plan holds some 340,000 tracked objects once its layout is built (the navmesh's and
shore index's triangles and rings, the passes' poses and segments) and half as many again by
its end. CPython's full collection runs each time the objects that survived collections
grow by a quarter, and scans every one of them: 17 full collections were 3.4 s of Lake
Hartwell's boat plan (0.6 s of the plane's), each stopping every thread. Almost all of these
objects live as long as the plan, and what they leave behind is freed by reference counting
(the collector only ever finds cycles). So while a plan runs, whatever survives a full
collection is frozen (``gc.freeze``): the next one scans only what is new.
"""

from __future__ import annotations

import gc
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["survivors_frozen"]

_lock = threading.Lock()
_active = 0  # plans inside survivors_frozen() (threads may run several at once)
_frozen_before = 0  # objects the program had frozen itself when the first plan began


def _freeze_after_full(phase: str, info: dict[str, Any]) -> None:
    if phase == "stop" and info["generation"] == 2:
        gc.freeze()


@contextmanager
def survivors_frozen() -> Iterator[None]:
    """Freeze what survives each full collection until the last plan running ends; then it
    is collectable again (unless the program had frozen objects itself: ``gc.freeze`` has no
    undo for some objects only, so theirs and the plan's stay frozen)."""
    global _active, _frozen_before
    with _lock:
        if _active == 0:
            _frozen_before = gc.get_freeze_count()
            gc.callbacks.append(_freeze_after_full)
        _active += 1
    try:
        yield
    finally:
        with _lock:
            _active -= 1
            if _active == 0:
                gc.callbacks.remove(_freeze_after_full)
                if _frozen_before == 0:
                    gc.unfreeze()
