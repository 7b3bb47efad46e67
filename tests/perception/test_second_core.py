"""The check's helper thread: a shared batch gives what a loop gives, in order, whether
the helper is free, busy or the one asking, and an exception reaches the caller."""

from __future__ import annotations

import threading
import time

import pytest

from perception.second_core import helper, shared_map


def test_results_in_order_with_the_helper_taking_a_share():
    threads: set[str] = set()

    def slow_square(x: int) -> int:
        threads.add(threading.current_thread().name)
        time.sleep(0.01)  # a GIL-free call, as OpenCV's are
        return x * x

    assert shared_map(slow_square, list(range(12))) == [x * x for x in range(12)]
    assert len(threads) == 2  # the caller and the helper both took items


def test_a_busy_helper_leaves_the_caller_doing_them_all():
    release = threading.Event()
    busy = helper().submit(release.wait)  # the map's side, still running
    try:
        names = shared_map(lambda _: threading.current_thread().name, list(range(5)))
        assert set(names) == {threading.current_thread().name}
    finally:
        release.set()
        busy.result()
    # the cancelled share did not linger: the helper is free for the next job
    assert helper().submit(lambda: 7).result(timeout=5) == 7


def test_asked_from_the_helper_itself_it_runs_there_without_waiting_on_itself():
    out = helper().submit(shared_map, lambda x: x + 1, [1, 2, 3]).result(timeout=5)
    assert out == [2, 3, 4]


@pytest.mark.parametrize("bad", [0, 5, 11])
def test_an_exception_reaches_the_caller(bad):
    def fn(x: int) -> int:
        time.sleep(0.002)
        if x == bad:
            raise ValueError(f"item {x}")
        return x

    with pytest.raises(ValueError, match=f"item {bad}"):
        shared_map(fn, list(range(12)))
    assert helper().submit(lambda: "free").result(timeout=5) == "free"
