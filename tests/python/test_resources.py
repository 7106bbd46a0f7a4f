"""Stage times and peak memory: a stage's peak counts what this process and its children held
at their highest during that stage, and no earlier stage's."""

from __future__ import annotations

import multiprocessing
import time

import numpy as np
import pytest

from afford.resources import Stages, own_peak_mb, reset_own_peak


def _hold(mb: int, seconds: float) -> None:
    block = np.ones(mb * 2**20 // 8)
    time.sleep(seconds)
    del block


@pytest.mark.skipif(not reset_own_peak(), reason="needs Linux's /proc/self/clear_refs")
def test_stage_peaks_count_this_process_and_its_children() -> None:
    stages = Stages()
    with stages("big"):
        block = np.ones(300 * 2**20 // 8)  # 300 MB, touched
        del block
    with stages("small"):
        time.sleep(0.1)
    with stages("child"):
        p = multiprocessing.get_context("spawn").Process(target=_hold, args=(400, 1.5))
        p.start()
        p.join()
    r = stages.as_json()
    base = r["small"]["peak_rss_mb"]
    assert r["big"]["peak_rss_mb"] >= base + 290  # the 300 MB, gone before the next stage began
    assert r["child"]["peak_rss_mb"] >= base + 390  # the child's 400 MB, sampled while it held them
    assert r["small"]["seconds"] >= 0.1 and r["child"]["seconds"] >= 1.5
    assert stages.peak_rss_mb() == max(v["peak_rss_mb"] for v in r.values())
    assert own_peak_mb() < base + 290  # the reset took


def test_navigation_runs_numpy_on_one_blas_thread_and_gives_the_threads_back(monkeypatch: pytest.MonkeyPatch
                                                                              ) -> None:
    """Navigator.navigate decides inside one_blas_thread: every BLAS library numpy loaded runs one
    thread there, and as many as before once the run is over."""
    from threadpoolctl import threadpool_info

    from afford.execution import navigator
    from afford.resources import one_blas_thread

    def blas() -> list[int]:
        return [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]

    before = blas()
    assert before  # numpy's BLAS is loaded
    with one_blas_thread():
        assert set(blas()) == {1}
    assert blas() == before
    seen: list[list[int]] = []

    class Probe(navigator.Navigator):
        def __init__(self) -> None:  # noqa: D107 - only navigate's loop is under test
            self.policy = type("P", (), {"name": "probe"})()
            self.run = None

        def step(self) -> None:  # type: ignore[override]
            seen.append(blas())

    Probe().navigate(2)
    assert seen == [[1] * len(before)] * 2 and blas() == before
