"""``afford bench network``: does a network on the grid tensor earn its place beside the kernel SVM?

The networks are learned and scored by afford.learning.network_runner (learn_networks: on a
model's split, or a learning curve's); this module holds the block their committed runs make in
the documentation and the bars they are held to."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from afford.learning.network_runner import best_ensemble, earns_place, svm_source

__all__ = ["SMALL_STORE_BAR", "best_ensemble", "clears_small_store_bar", "earns_place", "lowest", "markdown"]


def _of_outcome(r: dict[str, Any]) -> str:
    """What a run's learners predicted, for its labels: nothing for success (runs before outcomes
    were recorded learned success), " of staying clean" for the clean outcome."""
    return " of staying clean" if r.get("outcome", "success") == "clean" else ""


#: Issue 26's bar at 2,000 training trials of a 3,000-trial store (1,000 held out): every behaviour's
#: held-out accuracy at least ``every``, their mean at least ``mean``.
SMALL_STORE_BAR = {"every": 0.89, "mean": 0.90}


def clears_small_store_bar(accuracy: dict[str, float], r: dict[str, Any]) -> bool:
    """Whether one learner's held-out accuracies (``accuracy``, with its "mean") of a run clear SMALL_STORE_BAR."""
    return lowest(accuracy, r) >= SMALL_STORE_BAR["every"] and accuracy["mean"] >= SMALL_STORE_BAR["mean"]


def lowest(accuracy: dict[str, float], r: dict[str, Any]) -> float:
    """The lowest of a run's behaviours' held-out accuracies in ``accuracy`` (one learner's)."""
    return min(accuracy[n] for n in r["behaviours"])


def markdown(results: Sequence[dict[str, Any]], paths: Sequence[str]) -> str:
    """The table of one or more runs (each a model's split), and what they decide."""
    rows = ["| split | learner | " + " | ".join(results[0]["behaviours"]) + " | mean |",
            "| --- | --- | " + " | ".join("---" for _ in results[0]["behaviours"]) + " | --- |"]

    def row(split: str, label: str, acc: dict[str, float]) -> str:
        return (f"| {split} | {label} | " + " | ".join(f"{100 * acc[n]:.1f}" for n in results[0]["behaviours"])
                + f" | **{100 * acc['mean']:.2f}** |")

    for r in results:
        split = f"{r['n_train']:,} / {r['n_test']:,} of `{r['store']}`"
        of = _of_outcome(r)
        rows.append(row(split, f"{r['kernel']} SVM{of} (`{svm_source(r)}`)",
                        {**r["svm"]["test_accuracy"], "mean": r["svm"]["mean"]}))
        for s in r["per_seed"]:
            rows.append(row(split, f"network{of}, seed {s['seed']}", s["test_accuracy"]))
        for e in r["ensembles"][1:]:
            rows.append(row(split, f"{e['networks']} networks{of}", e["test_accuracy"]))
        last = r["ensembles"][-1]
        if "with_svm" in last:
            many = "s" * (last["networks"] > 1)
            rows.append(row(split, f"{last['networks']} network{many} and the SVM{of}", last["with_svm"]))
    verdicts = []
    for r, path in zip(results, paths, strict=True):
        gain = 100 * (best_ensemble(r)["test_accuracy"]["mean"] - r["svm"]["mean"])
        many = len(r["seeds"]) > 1
        verdicts.append(f"at {r['n_train']:,} training trials "
                        + (f"the {len(r['seeds'])} networks together " if many else "the network ")
                        + ("gain" if gain >= 0 else "lose") + ("" if many else "s")
                        + f" {abs(gain):.2f} points of mean held-out accuracy on the "
                        f"{r['kernel']} SVM{_of_outcome(r)} of the same trials, against a standard error of "
                        f"{100 * r['standard_error']:.2f}: {'more' if earns_place(r) else 'not more'} than it, "
                        f"its lowest behaviour {100 * lowest(best_ensemble(r)['test_accuracy'], r):.1f}% "
                        f"(`{path}`; {np.median([s['seconds'] for s in r['per_seed']]):.0f} s per network, the "
                        f"median of the seeds, on {r['machine']['cores']} cores "
                        f"of an {r['machine']['cpu']}, {r['decide_ms_per_scan']:.1f} ms to decide every behaviour "
                        "from one scan with numpy)")
    text = "; ".join(verdicts)
    return "\n".join(rows) + "\n\n" + "Held-out accuracy (%) of each behaviour. " + text[0].upper() + text[1:] + "."
