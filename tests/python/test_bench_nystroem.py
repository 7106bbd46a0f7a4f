"""afford bench nystroem: the approximation's accuracies are those of its own fit (the twins through
their mirror images), the table's means are the behaviours', and the committed figures back the
learning page's choice of NYSTROEM_COMPONENTS."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from afford.bench import nystroem
from afford.exploration import Repository
from afford.learning import search, svm
from afford.learning.runner import _mirror

ROOT = Path(__file__).resolve().parents[2]


def test_each_accuracy_is_that_of_its_own_fit_and_twins_see_the_mirror(
        complex_store: Callable[[str, int, int], Path]) -> None:
    store = complex_store("nystroem", 80, 44)
    r = nystroem.run(store, n_train=60, n_test=20, components=(15, 60), jobs=1, n_neighbors=3, cv=3)
    repo = Repository.open(store)
    assert list(r["behaviours"]) == repo.behaviour_names and r["components"] == [15, 60]
    train, test = repo.split(60, 20, seed=0)
    mirror = _mirror(repo, repo.behaviour_names)
    X, ys = repo.datasets(None, train)
    Xt, yts = repo.datasets(None, test)
    b = r["behaviours"]["turn-sharp-left"]
    # The same search again, for its relevant features and exact models.
    models = search.learn_behaviours(X, ys, kernel="rbf", mirror=mirror, n_jobs=1, n_neighbors=3, cv=3)
    rel = models["turn-sharp-left"].relevant_
    A = np.concatenate([X[:, rel], mirror.features(X, rel)]).astype(np.float64)
    y = np.concatenate([ys["turn-sharp-left"], ys["turn-sharp-right"]])
    mean, scale, gamma, basis, dual, b0 = svm.fit_nystroem_svm(A, y, b["C"], b["gamma_scale"], components=15)
    for name, At in (("turn-sharp-left", Xt[:, rel]), ("turn-sharp-right", mirror.features(Xt, rel))):
        decision = svm.rbf_kernel((At.astype(np.float64) - mean) / scale, basis, gamma) @ dual + b0
        accuracy = np.mean((decision > 0) == yts[name])
        assert r["behaviours"][name]["nystroem"]["15"]["accuracy"] == pytest.approx(accuracy)
        assert r["behaviours"][name]["exact"] == pytest.approx(np.mean(models[name].predict(Xt) == yts[name]))
    table = nystroem.markdown(r)
    mean_row = next(line for line in table.splitlines() if line.startswith("| mean |"))
    assert f"{np.mean([v['exact'] for v in r['behaviours'].values()]):.2%}" in mean_row
    with pytest.raises(ValueError, match="too few for 80 training and 20 test trials"):
        nystroem.run(store, n_train=80, n_test=20)


def test_the_committed_figures_back_the_shipped_number_of_components() -> None:
    """The learning page says the approximation came within about a point of the exact fit at the
    components measured, and afford fits it with one of them (NYSTROEM_COMPONENTS)."""
    r = json.loads((ROOT / "bench" / "results" / "nystroem.json").read_text())
    m = nystroem.means(r)
    assert svm.NYSTROEM_COMPONENTS in r["components"] and r["n_train"] >= 8000
    assert all(m["exact"] - m[str(c)] <= 0.01 for c in r["components"]), m
    assert 2 * r["n_train"] <= svm.EXACT_RBF_ROWS  # measured where the exact fit is what learn does
    # The learning page's 50,000-trial model is that approximation, at that number of components.
    learned = json.loads((ROOT / "docs" / "results" / "learn-50k-s7050.json").read_text())["info"]["results"]
    assert 2 * learned["train"] > svm.EXACT_RBF_ROWS
    assert {(b["kernel_fit"], b["n_support"]) for b in learned["behaviours"].values()} == {
        ("nystroem", svm.NYSTROEM_COMPONENTS)}
