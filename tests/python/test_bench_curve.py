"""afford bench curve: nested training sets tested on the same held-out trials, each size's
figures those afford learn gives on its split, a checkpoint that resumes and refuses another run's,
the line through the points and where it reaches a target; and the committed curve's figures."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from afford import thesis
from afford.bench import curve
from afford.exploration import Repository
from afford.learning import svm
from afford.learning.runner import learn_repository

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def store(complex_store: Callable[[str, int, int], Path]) -> Path:
    return complex_store("curve", 80, 45)


def test_a_size_gives_what_afford_learn_gives_on_its_split(store: Path) -> None:
    r = curve.run(store, sizes=(60,), n_test=20, jobs=1, noise_trials=2, n_neighbors=3, cv=3)
    repo = Repository.open(store)
    perm = np.random.default_rng(0).permutation(repo.committed())
    _, learned = learn_repository(repo, split=(np.sort(perm[:60]), np.sort(perm[-20:])), kernel="rbf", clean=False,
                                  n_jobs=1, compare=False, noise_trials=0, n_neighbors=3, cv=3)
    size = r["sizes"][0]
    for name, b in learned["behaviours"].items():
        assert size["accuracy"]["rbf"][name] == b["test_accuracy"]
        assert size["accuracy"]["linear"][name] == b["linear"]["test_accuracy"]
        assert size["kernel_fit"][name] == "exact"  # 120 rows: far below EXACT_RBF_ROWS
    assert r["noise_ceiling"]["trials"] == 2 and set(r["noise_ceiling"]["ceiling"]) == set(repo.behaviour_names)
    with pytest.raises(ValueError, match="too few for 70 training and 20 test trials"):
        curve.run(store, sizes=(70,), n_test=20)


def test_sizes_are_nested_on_one_test_and_a_checkpoint_resumes(store: Path, tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[tuple[np.ndarray, np.ndarray]] = []

    def one(repo: Any, train: np.ndarray, test: np.ndarray, jobs: int, progress: bool, **settings: Any
            ) -> dict[str, Any]:
        seen.append((train, test))
        acc = {name: 0.8 + 1e-3 * len(train) for name in repo.behaviour_names}
        return {"n_train": len(train), "seconds": 1.0, "peak_rss_mb": 1.0, "streamed": False,
                "accuracy": {"rbf": acc, "linear": acc}, "kernel_fit": dict.fromkeys(acc, "exact"),
                "n_relevant": dict.fromkeys(acc, 1)}

    monkeypatch.setattr(curve, "_one", one)
    checkpoint = tmp_path / "curve.json"
    r = curve.run(store, sizes=(40, 10, 20), n_test=20, noise_trials=0, checkpoint=checkpoint)
    assert [s["n_train"] for s in r["sizes"]] == [10, 20, 40]
    (t10, test), (t20, _), (t40, _) = seen
    assert all(np.array_equal(test, s[1]) for s in seen)
    assert set(t10) < set(t20) < set(t40) and not set(t40) & set(test)
    # Killed after two sizes: the checkpoint holds them, and a run on it learns only the third.
    held = json.loads(checkpoint.read_text())
    held["sizes"] = held["sizes"][:2]
    checkpoint.write_text(json.dumps(held))
    seen.clear()
    again = curve.run(store, sizes=(10, 20, 40), n_test=20, noise_trials=0, checkpoint=checkpoint)
    assert [len(s[0]) for s in seen] == [40] and again["sizes"] == r["sizes"]
    # Another split's checkpoint, or a torn one, is refused by name; nothing is learned.
    seen.clear()
    with pytest.raises(ValueError, match="checkpoint of another run .* split seed 0, 20 test trials"):
        curve.run(store, sizes=(10,), n_test=10, checkpoint=checkpoint)
    checkpoint.write_bytes(checkpoint.read_bytes()[:57])
    with pytest.raises(ValueError, match=f"{checkpoint}: not a checkpoint of afford bench curve"):
        curve.run(store, sizes=(10,), n_test=20, checkpoint=checkpoint)
    checkpoint.write_bytes(b"\xff\xfe{")
    with pytest.raises(ValueError, match="not a checkpoint"):
        curve.run(store, sizes=(10,), n_test=20, checkpoint=checkpoint)
    assert not seen


def test_the_line_gains_per_doubling_and_says_where_it_reaches_a_target() -> None:
    # 80% at 4,000 trials, one point per doubling: 92% at 4,000 * 2^12, the thesis's 94% at 4,000 * 2^14.
    points = [(1000, 0.5), *((4000 * 2 ** k, 0.80 + 0.01 * k) for k in range(4))]
    f = curve.fit_line(points)
    assert f["per_doubling"] == pytest.approx(0.01) and f["sizes"] == [4000, 8000, 16000, 32000]
    assert f["rms_residual"] == pytest.approx(0, abs=1e-12)  # the 1,000-trial point is not fitted
    assert f["trials_to_reach"]["0.92"] == pytest.approx(4000 * 2 ** 12)
    assert f["trials_to_reach"][f"{thesis.ACCURACY:g}"] == pytest.approx(4000 * 2 ** 14)
    flat = curve.fit_line([(4000, 0.9), (8000, 0.9), (16000, 0.89)])
    assert flat["per_doubling"] < 0 and set(flat["trials_to_reach"].values()) == {None}
    assert "never" in curve._trials(None)
    with pytest.raises(ValueError, match="two sizes of at least 4000 trials"):
        curve.fit_line([(1000, 0.8), (4000, 0.85)])


def test_a_missing_store_is_one_line_naming_the_command_that_makes_it(tmp_path: Path) -> None:
    missing = tmp_path / "none.zarr"
    p = subprocess.run([sys.executable, "-m", "afford.cli", "bench", "curve", "--store", str(missing)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode != 0 and "Traceback" not in p.stderr
    assert f"{missing}: no such store; explore it first (afford explore" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    # A checkpoint given to a suite that keeps none is refused rather than ignored.
    p = subprocess.run([sys.executable, "-m", "afford.cli", "bench", "kernels", "--checkpoint", str(tmp_path / "c")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode != 0 and len(p.stderr.strip().splitlines()) == 1
    assert p.stderr.strip().endswith("--checkpoint is the curve suite's (afford bench curve); the kernels suite "
                                     "keeps none")


def test_the_committed_curve() -> None:
    """The learning page's curve: 1,000 to 48,000 training trials on one test set of 2,000, both
    learners at every size, the kernel fitted as afford learn fits it at that size, and its lines
    those of its points."""
    r = json.loads((ROOT / "bench" / "results" / "curve.json").read_text())
    n = [s["n_train"] for s in r["sizes"]]
    assert n == sorted(n) and n[0] <= 1000 and n[-1] >= 48000 and r["n_test"] == 2000
    assert n[-1] + r["n_test"] <= r["store_trials"]
    for s in r["sizes"]:
        assert set(s["accuracy"]) == set(curve.LEARNERS)
        assert all(set(a) == set(r["behaviours"]) for a in s["accuracy"].values())
        assert set(s["kernel_fit"].values()) == {svm.kernel_fit("rbf", 2 * s["n_train"])}
    assert r["extrapolation"] == curve.extrapolation(r)
    assert r["noise_ceiling"]["trials"] >= 300 and curve.noise_mean(r) is not None
    assert (ROOT / "docs" / "images" / "learning_curve.png").is_file()
    # The check on another store: other trials, the same test size, both learners, its own lines.
    check = json.loads((ROOT / "bench" / "results" / "curve-s7150.json").read_text())
    assert check["store_run_seed"] != r["store_run_seed"] and check["n_test"] == r["n_test"]
    assert [s["n_train"] for s in check["sizes"]] == [k for k in n if k <= check["store_trials"] - check["n_test"]]
    assert all(set(s["accuracy"]) == set(curve.LEARNERS) for s in check["sizes"])
    assert check["extrapolation"] == curve.extrapolation(check)
