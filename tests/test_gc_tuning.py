"""The collector's tuning while a plan runs: survivors frozen, everything as it was after."""

import gc

from mission_planner.gc_tuning import survivors_frozen


def test_survivors_of_a_full_collection_are_frozen_until_the_last_plan_ends():
    assert gc.get_freeze_count() == 0
    callbacks = list(gc.callbacks)
    with survivors_frozen():
        with survivors_frozen():  # a second plan at once (another thread)
            gc.collect()
            assert gc.get_freeze_count() > 0
        gc.collect(1)  # a young collection freezes nothing more, and nothing thaws yet
        assert gc.get_freeze_count() > 0
    assert gc.get_freeze_count() == 0
    assert gc.callbacks == callbacks


def test_what_a_program_froze_itself_stays_frozen():
    gc.freeze()
    try:
        before = gc.get_freeze_count()
        with survivors_frozen():
            gc.collect()
        assert gc.get_freeze_count() >= before
    finally:
        gc.unfreeze()


def test_cyclic_garbage_is_still_collected_after_the_plan():
    class Node:
        pass

    with survivors_frozen():
        a, b = Node(), Node()
        a.other, b.other = b, a
        gc.collect()  # a and b survive (still named) and are frozen
        del a, b
    assert gc.collect() >= 2  # thawed: the cycle is found
