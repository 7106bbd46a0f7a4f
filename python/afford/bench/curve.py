"""``afford bench curve``: the learning curve to 50,000 trials. `afford learn` with the RBF kernel
(its linear SVMs tested beside it in the same run) on 1,000 to 48,000 training trials of one store,
every size tested on the same 2,000 held-out trials; the outcomes' own noise ceiling on those
trials; and where the curve, extended as a straight line in the logarithm of the trials, would
reach the thesis's ~94% and the issue's 92%.

The training sets are nested (the first n of one seeded permutation of the store's trials, its last
n_test held out), so that a point differs from the next only by more experience. Each size learns as
`afford learn` would at that size: above EXACT_RBF_ROWS rows the kernel's final fit is Nystroem's
approximation, above STREAM_ABOVE_BYTES of features ReliefF is streamed over the store; each point
says which. The clean models are not learned (they do not decide accuracy, and take half the time).

A run is long (about half an hour on two cores to 48,000), so each size is written to the
checkpoint as it finishes and a run given the same checkpoint, store, split and test trials goes on
from the sizes it holds.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford import thesis
from afford.resources import machine

DEFAULT_STORE = "data/complex-50k-s7050.zarr"
SIZES = (1000, 2000, 4000, 8000, 16000, 32000, 48000)
N_TEST = 2000
#: Held-out trials simulated again, perturbed, for the noise ceiling (each is 4 × 7 full simulations).
NOISE_TRIALS = 300
#: The straight line in log2(trials) is fitted to the sizes from this one on (below it the curve bends).
FIT_FROM = 4000
#: Accuracies the extrapolation is asked about: the issue's bar for every behaviour, the thesis's figure.
TARGETS = (0.92, thesis.ACCURACY)
LEARNERS = ("rbf", "linear")


def run(store: str | Path = DEFAULT_STORE, sizes: Sequence[int] = SIZES, n_test: int = N_TEST, jobs: int = -1,
        seed: int = 0, noise_trials: int = NOISE_TRIALS, checkpoint: str | Path | None = None,
        progress: bool = False, **settings: Any) -> dict[str, Any]:
    """Every size learned (kernel and linear SVMs) on the first n trials of a seeded permutation of
    the store's and tested on its last n_test; the noise ceiling over the first ``noise_trials``
    test trials; the extrapolation (extrapolation); ``settings`` are the search's (SearchConfig).
    With a checkpoint, each size is written there as it finishes, and the sizes a matching
    checkpoint already holds are not learned again.

    Raises
    ------
    ValueError
        When the store is missing or holds too few trials for the largest size and the test trials,
        or the checkpoint is of another store, split or test.
    """
    from afford.exploration import Repository
    from afford.learning.runner import noise_of

    if not Path(store).exists():
        raise ValueError(f"{store}: no such store; explore it first (afford explore --env complex --trials 50000 "
                         f"--seed 7050 --out {store}, about half an hour on two cores)")
    repo = Repository.open(store)
    trials = np.random.default_rng(seed).permutation(repo.committed())
    if max(sizes) + n_test > len(trials):
        raise ValueError(f"{store} holds {len(trials)} trials: too few for {max(sizes)} training and {n_test} test "
                         "trials")
    test = np.sort(trials[-n_test:])
    out = {"suite": "curve", "store": str(store), "store_trials": len(trials),
           "store_run_seed": repo.attrs.get("run_seed"), "split_seed": seed, "n_test": n_test,
           "behaviours": repo.behaviour_names, "sizes": []}
    done = _resumed(checkpoint, out)
    for n in sorted(sizes):
        if n in done:
            continue
        done[n] = _one(repo, np.sort(trials[:n]), test, jobs, progress, **settings)
        out["sizes"] = [done[k] for k in sorted(done) if k in sizes]
        if checkpoint is not None:
            _write(checkpoint, {**out, "machine": machine()})
        print(format_size(done[n]), flush=True)
    out["sizes"] = [done[k] for k in sorted(done) if k in sizes]
    noise = noise_of(repo, repo.behaviour_names, test[:noise_trials], jobs) if noise_trials else {"trials": 0}
    out["noise_ceiling"] = {k: noise.get(k) for k in ("trials", "ceiling", "why") if k in noise}
    out["extrapolation"] = extrapolation(out)
    out["machine"] = machine()
    return out


def _one(repo: Any, train: np.ndarray, test: np.ndarray, jobs: int, progress: bool, **settings: Any
         ) -> dict[str, Any]:
    """One size learned as afford learn would, without the clean models and the checks: its held-out
    accuracy per learner and behaviour, how the kernel was fitted, the time and memory."""
    from afford.learning.runner import learn_repository

    _, r = learn_repository(repo, split=(train, test), kernel="rbf", clean=False, n_jobs=jobs, progress=progress,
                            compare=False, curve=(), noise_trials=0, **settings)
    b = r["behaviours"]
    return {"n_train": int(len(train)), "seconds": r["seconds"], "peak_rss_mb": r["peak_rss_mb"],
            "streamed": bool(r.get("streamed", False)),
            "accuracy": {"rbf": {k: v["test_accuracy"] for k, v in b.items()},
                         "linear": {k: v["linear"]["test_accuracy"] for k, v in b.items()}},
            "kernel_fit": {k: v["kernel_fit"] for k, v in b.items()},
            "n_relevant": {k: v["n_relevant"] for k, v in b.items()},
            "stages": {k: {"seconds": v["seconds"], "peak_rss_mb": v["peak_rss_mb"]} for k, v in r["stages"].items()}}


def _resumed(checkpoint: str | Path | None, out: dict[str, Any]) -> dict[int, dict[str, Any]]:
    """The sizes a checkpoint of the same store, split and test already holds, by training trials."""
    if checkpoint is None or not Path(checkpoint).exists():
        return {}
    try:
        held = json.loads(Path(checkpoint).read_text())
        same = all(held.get(k) == out[k] for k in ("suite", "store", "store_trials", "split_seed", "n_test"))
        sizes = {int(s["n_train"]): s for s in held["sizes"]}
    except (ValueError, KeyError, TypeError, UnicodeDecodeError) as e:
        raise ValueError(f"{checkpoint}: not a checkpoint of afford bench curve ({e}); remove it to start again") \
            from None
    if not same:
        raise ValueError(f"{checkpoint} is a checkpoint of another run ({held.get('store')}, split seed "
                         f"{held.get('split_seed')}, {held.get('n_test')} test trials): remove it to start again")
    return sizes


def _write(path: str | Path, payload: dict[str, Any]) -> None:
    """The checkpoint, replaced whole (a killed run leaves the previous one)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(payload, indent=1))
    tmp.replace(path)


def means(size: dict[str, Any], learner: str) -> float:
    """A size's mean held-out accuracy over the behaviours, for one learner."""
    return float(np.mean(list(size["accuracy"][learner].values())))


#: The stages only the kernel adds to afford learn; the others are the linear pipeline's.
KERNEL_STAGES = ("kernel_search", "kernel_final_fit")


def kernel_time_ratio(size: dict[str, Any]) -> float:
    """A size's learning time with the kernel over that of the linear pipeline alone, in the same
    run: every stage, over every stage but those only the kernel adds."""
    total = sum(v["seconds"] for v in size["stages"].values())
    return total / (total - sum(size["stages"].get(k, {}).get("seconds", 0.0) for k in KERNEL_STAGES))


def series(r: dict[str, Any]) -> dict[str, list[tuple[int, float]]]:
    """The curves the figures speak of, as (training trials, held-out accuracy): each learner's
    mean, the kernel's move-forward and its lowest behaviour at each size."""
    sizes = r["sizes"]
    return {"rbf mean": [(s["n_train"], means(s, "rbf")) for s in sizes],
            "linear mean": [(s["n_train"], means(s, "linear")) for s in sizes],
            "rbf move-forward": [(s["n_train"], s["accuracy"]["rbf"]["move-forward"]) for s in sizes],
            "rbf lowest": [(s["n_train"], min(s["accuracy"]["rbf"].values())) for s in sizes]}


def fit_line(points: Sequence[tuple[int, float]], fit_from: int = FIT_FROM) -> dict[str, Any]:
    """Least squares accuracy = a + b log2(trials) over the points from ``fit_from`` trials on: b is
    the points gained per doubling; for each target, the trials at which the line reaches it (None
    when the line does not rise)."""
    used = [(n, a) for n, a in points if n >= fit_from]
    if len(used) < 2:
        raise ValueError(f"the line needs two sizes of at least {fit_from} trials, got {[n for n, _ in points]}")
    x = np.log2([n for n, _ in used])
    y = np.array([a for _, a in used])
    b, a = np.polyfit(x, y, 1)
    residual = float(np.sqrt(np.mean((a + b * x - y) ** 2)))
    reach = {f"{t:g}": (None if b <= 0 else float(2 ** ((t - a) / b))) for t in TARGETS}
    return {"intercept": float(a), "per_doubling": float(b), "rms_residual": residual,
            "sizes": [int(n) for n, _ in used], "trials_to_reach": reach}


def extrapolation(r: dict[str, Any]) -> dict[str, Any]:
    """fit_line for each curve of series."""
    return {name: fit_line(points) for name, points in series(r).items()
            if len([n for n, _ in points if n >= FIT_FROM]) >= 2}


def format_size(s: dict[str, Any]) -> str:
    return (f"{s['n_train']} training trials: {s['seconds']:.0f} s, peak {s['peak_rss_mb']:,.0f} MB, mean held-out "
            f"rbf {means(s, 'rbf'):.2%} (move-forward {s['accuracy']['rbf']['move-forward']:.2%}), linear "
            f"{means(s, 'linear'):.2%}" + (", streamed" if s["streamed"] else ""))


def format_result(r: dict[str, Any]) -> str:
    lines = [f"curve: {r['store']} ({r['store_trials']} trials), tested on {r['n_test']}"]
    lines += [format_size(s) for s in r["sizes"]]
    for name, f in r.get("extrapolation", {}).items():
        lines.append(f"{name}: {100 * f['per_doubling']:+.2f} points per doubling; " + ", ".join(
            f"{float(t):.0%}: {_trials(n)}" for t, n in f["trials_to_reach"].items()))
    return "\n".join(lines)


def _trials(n: float | None) -> str:
    """Trials the line reaches a target at, as a reader takes it in."""
    if n is None:
        return "never (the line does not rise)"
    if n >= 1e9:  # no more than a direction at this distance from the points
        return "beyond 10⁹ trials"
    return f"{1000 * round(n / 1000):,} trials" if n >= 10_000 else f"{100 * round(n / 100):,} trials"


def noise_mean(r: dict[str, Any]) -> float | None:
    """The mean over the behaviours of the noise ceiling, None when it was not measured."""
    ceiling = (r.get("noise_ceiling") or {}).get("ceiling")
    return float(np.mean(list(ceiling.values()))) if ceiling else None


BEGIN, END = "<!-- bench-curve:begin -->", "<!-- bench-curve:end -->"


def markdown(r: dict[str, Any], results: str = "bench/results/curve.json") -> str:
    """The learning page's table: each size's held-out accuracy per behaviour with the kernel, the
    means of both learners, how the kernel was fitted; then the noise ceiling and the extrapolation;
    ``results`` is the committed file it comes from."""
    names = r["behaviours"]
    lines = ["| training trials | " + " | ".join(names) + " | mean, RBF | mean, linear | RBF fit | minutes "
             "(with the kernel ÷ linear alone) |",
             "| --- | " + " | ".join("---" for _ in names) + " | --- | --- | --- | --- |"]
    for s in r["sizes"]:
        fits = set(s["kernel_fit"].values())
        fit = ("exact" if fits == {"exact"} else "Nystroem" if fits == {"nystroem"} else "mixed") + (
            ", streamed" if s["streamed"] else "")
        lines.append(f"| {s['n_train']:,} | " + " | ".join(f"{s['accuracy']['rbf'][n]:.1%}" for n in names)
                     + f" | {means(s, 'rbf'):.2%} | {means(s, 'linear'):.2%} | {fit} | {s['seconds'] / 60:.1f} "
                     f"({kernel_time_ratio(s):.2f}×) |")
    noise = r.get("noise_ceiling") or {}
    if noise.get("ceiling"):
        lines.append("| noise ceiling | " + " | ".join(f"{noise['ceiling'][n]:.1%}" for n in names)
                     + f" | {noise_mean(r):.2%} | | | |")
    m = r["machine"]
    lines += ["", f"*`afford bench curve` ({m['date']}, {m['cores']} cores, {m['cpu']}): `afford learn` (RBF kernel, "
              f"its linear SVMs tested in the same run; no clean models) on the first n of a seeded permutation of "
              f"the {r['store_trials']:,} trials of `{r['store']}` (run seed {r['store_run_seed']}), every size "
              f"tested on the same {r['n_test']:,} held-out trials (a standard error of about "
              f"{100 * math.sqrt(0.9 * 0.1 / r['n_test']):.1f} points at 90%); the noise ceiling over "
              f"{noise.get('trials', 0):,} of them. Results: `{results}`.*"]
    lines += ["", "| curve | points per doubling (fitted from " + f"{FIT_FROM:,} trials) | "
              + " | ".join(f"{t:.0%} reached at" for t in TARGETS) + " |",
              "| --- | --- | " + " | ".join("---" for _ in TARGETS) + " |"]
    for name, f in r.get("extrapolation", {}).items():
        lines.append(f"| {name} | {100 * f['per_doubling']:+.2f} | "
                     + " | ".join(_trials(f["trials_to_reach"][f"{t:g}"]) for t in TARGETS) + " |")
    lines += ["", "*Extrapolated, not measured: a straight line in the logarithm of the trials through the sizes "
              f"from {FIT_FROM:,} on; a curve that flattens reaches each figure later than it says, or never.*"]
    return "\n".join(lines)


def save_picture(path: str | Path, r: dict[str, Any], check: dict[str, Any] | None = None,
                 networks: Sequence[dict[str, Any]] = ()) -> Path:
    """Held-out accuracy against training trials (logarithmic): each learner's mean, the kernel's
    move-forward and its band of behaviours, the extrapolated line of the kernel's mean, the noise
    ceiling and the thesis's ~94%; with ``check`` (the curve of another store), its kernel's mean;
    with ``networks`` (afford bench network results), the ensembles' means of those run on either
    curve's store (and split: the bench takes the curve's)."""
    from matplotlib.ticker import FuncFormatter

    from afford.pictures.figures import save_figure, subplots

    fig, ax = subplots(figsize=(10, 4.5), dpi=120)
    n = [s["n_train"] for s in r["sizes"]]
    low = [100 * min(s["accuracy"]["rbf"].values()) for s in r["sizes"]]
    high = [100 * max(s["accuracy"]["rbf"].values()) for s in r["sizes"]]
    ax.fill_between(n, low, high, color="C0", alpha=0.15, label="RBF SVM: lowest to highest behaviour")
    curves = series(r)
    for name, style, label in (("rbf mean", "o-C0", "RBF SVM, mean of the seven behaviours"),
                               ("rbf move-forward", "s--C0", "RBF SVM, move-forward"),
                               ("linear mean", "o-C1", "linear SVM, mean (the thesis's form)")):
        ax.plot(*zip(*[(k, 100 * a) for k, a in curves[name]], strict=True), style, linewidth=1.5, markersize=4,
                label=label)
    if check is not None:
        ax.plot(*zip(*[(k, 100 * a) for k, a in series(check)["rbf mean"]], strict=True), "D", color="C2",
                markerfacecolor="none", label=f"RBF SVM, mean, another store ({check['store']})")
    for store, fill in ((r["store"], "C4"), *([(check["store"], "none")] if check is not None else [])):
        runs = sorted((n["n_train"], 100 * n["ensembles"][-1]["test_accuracy"]["mean"]) for n in networks
                      if n["store"] == store)
        if runs:
            ax.plot(*zip(*runs, strict=True), "*", color="C4", markerfacecolor=fill, markersize=10,
                    label=f"grid networks, ensemble's mean ({store})")
    line = r.get("extrapolation", {}).get("rbf mean")
    top = 1_000_000
    if line:
        reach = line["trials_to_reach"][f"{thesis.ACCURACY:g}"]
        top = int(min(max(2 * max(n), reach or 0), 4e6))
        xs = np.geomspace(max(n), top, 20)
        ax.plot(xs, 100 * (line["intercept"] + line["per_doubling"] * np.log2(xs)), ":", color="C0",
                label=f"RBF mean extrapolated ({100 * line['per_doubling']:+.2f} points per doubling)")
    ceiling = noise_mean(r)
    if ceiling is not None:
        ax.axhline(100 * ceiling, color="0.4", linestyle="-.", linewidth=1,
                   label=f"noise ceiling, mean ({r['noise_ceiling']['trials']} trials re-simulated)")
    from afford.learning.svm import EXACT_RBF_ROWS

    switch = EXACT_RBF_ROWS / 2  # training trials whose rows and mirror images are EXACT_RBF_ROWS
    if min(n) < switch < max(n):
        ax.axvline(switch, color="0.6", linestyle=":", linewidth=1,
                   label=f"the kernel's final fit: exact below {switch:,.0f} trials, Nystroem above")
    ax.axhline(100 * thesis.ACCURACY, color="C3", linestyle="--", linewidth=1, label="thesis: ~94%")
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}"))  # 1,000 rather than 10^3
    ax.set(xlabel="training trials (and as many mirror images)", ylabel="held-out accuracy (%)",
           xlim=(0.8 * min(n), 1.2 * top))
    ax.set_title(f"Learning curve: {r['store']}, {r['n_test']:,} held-out trials", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the points, none hidden
    fig.tight_layout()
    return save_figure(fig, path)
