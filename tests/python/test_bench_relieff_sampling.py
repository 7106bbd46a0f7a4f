"""afford bench relieff-sampling: the share of ReliefF's choice kept on fewer trials, against the
estimator's own weights, and the committed figures behind the learning page's claim."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from afford.bench import relieff_sampling as rs
from afford.exploration import Repository
from afford.learning import ReliefF

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def store(complex_store: Callable[[str, int, int], Path]) -> Path:
    return complex_store("relieff-sampling", 40, 43)


def test_the_shares_kept_are_those_of_relieffs_own_weights(store: Path) -> None:
    """The reference is ReliefF on every training trial once; Algorithm 2's m is
    ReliefF(n_samples=m) on the same trials; a subset of all the training trials is the reference
    itself, so it keeps everything."""
    r = rs.run(store, n_train=30, n_test=10, samples=(12,), subsets=(15, 30), n_neighbors=3, jobs=2)
    k = round(0.011 * 35100)
    assert r["top"] == k == 386 and r["n_train"] == 30
    assert all(v == 1.0 for v in r["subsets"][1]["kept"].values())
    repo = Repository.open(store)
    train, _ = repo.split(30, 10, seed=0)
    for name in ("move-forward", "turn-sharp-left"):
        X, y = repo.dataset(name, np.sort(train))
        full = ReliefF(n_neighbors=3).fit(X, y).feature_importances_
        sampled = ReliefF(n_neighbors=3, n_samples=12, random_state=0).fit(X, y).feature_importances_
        half = ReliefF(n_neighbors=3).fit(X[:15], y[:15]).feature_importances_
        ref = rs.top(full, k)
        assert r["samples"][0]["kept"][name] == pytest.approx(rs.overlap(rs.top(sampled, k), ref))
        assert r["subsets"][0]["kept"][name] == pytest.approx(rs.overlap(rs.top(half, k), ref))
        assert r["subsets"][0]["kept"][name] < 1.0  # 15 trials of 30 do not choose the same
    with pytest.raises(ValueError, match="every size must be 2 .. 30"):
        rs.run(store, n_train=30, n_test=10, samples=(31,))


def test_the_committed_figures_back_the_learning_pages_claim() -> None:
    """The learning page says m sampled trials with neighbours among all keep more of the choice
    than a subset of as many trials on its own: so at every size in both, in the committed run."""
    r = json.loads((ROOT / "bench" / "results" / "relieff-sampling.json").read_text())
    subsets = {s["n"]: np.mean(list(s["kept"].values())) for s in r["subsets"]}
    samples = {s["m"]: np.mean(list(s["kept"].values())) for s in r["samples"]}
    both = sorted(set(subsets) & set(samples))
    assert both and all(samples[n] > subsets[n] for n in both), (samples, subsets)
    assert r["n_train"] >= 8000 and r["store_trials"] >= 10_000
