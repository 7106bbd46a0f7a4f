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
