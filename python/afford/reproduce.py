"""``afford reproduce``: chapter 6 of the thesis end to end, and one report beside the thesis's numbers.

Stages, each timed and each writing its own folder under ``out``:

1. ``explore/complex.zarr`` and ``explore/simple.zarr``: the exploration of Table 6.1 (Table 6.3);
2. ``learning/``: ReliefF, tau and a linear SVM per behaviour (Figure 6.2, Table 6.2, Figures
   6.3-6.5, perceptual economy);
3. ``generalisation/``: Table 6.4 on the simple store;
4. ``systematic/``: the sweeps of 6.4 (Figures 6.7-6.12), predicted beside simulated;
5. ``navigation/``: the cluttered room with the baseline (Figure 6.13);
6. ``evaluation/``: the first committed rooms never seen, on a patrol, beside the baseline and the
   oracle (afford evaluate, smaller; beyond the thesis);
7. ``apertures/``: gap widths (Figure 6.17);
8. ``body_scaling/``: other widths learning from scratch (beyond the thesis).

Then ``report.md`` and ``report.html`` (figures embedded) with every table next to the thesis's
numbers and how far afford's differ. Stores are resumed, so an interrupted run continues.
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from afford._moved import moved
from afford.report import reproduction as report  # the pictures and tables of what runs here


@dataclass(frozen=True)
class Sizes:
    """How big each stage is. ``full()`` is the thesis's; ``quick()`` runs in a few minutes."""

    complex_trials: int = 3000
    complex_train: int = 2000
    simple_trials: int = 1000
    cv: int = 5
    compare: tuple[str, ...] = ("move-forward",)  # behaviours of the learning report's classifier comparison
    systematic_size: int = 9
    navigation_steps: int = 60
    # The evaluation over rooms never seen (afford evaluate), smaller: the first committed rooms.
    evaluation_rooms: int = 1
    evaluation_steps: int = 50
    video: bool = True
    curve: tuple[float, ...] = (0.25, 0.5)  # the learning curve: fractions of the training trials also learned on
    noise_trials: int = 20                  # the noise ceiling: held-out trials re-simulated under tiny nudges
    body_scales: tuple[float, ...] = (0.7, 1.0, 1.4)
    body_trials: int = 1000

    @classmethod
    def full(cls) -> Sizes:
        return cls()

    @classmethod
    def quick(cls) -> Sizes:
        return cls(complex_trials=240, complex_train=160, simple_trials=160, cv=3, compare=(), systematic_size=3,
                   navigation_steps=8, evaluation_rooms=1, evaluation_steps=6, video=False, body_scales=(0.7, 1.4),
                   body_trials=96, curve=(),
                   noise_trials=2)


def run(out: str | Path, sizes: Sizes | None = None, workers: int | None = None, jobs: int = -1, seed: int = 0,
        progress: bool = True) -> dict[str, Any]:
    """Every stage into ``out``; returns the collected results (also written to results.json)."""
    import os

    from afford.bench.timing import stolen_share

    sizes = sizes if sizes is not None else Sizes.full()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    r = _Reproduction(folder, sizes, workers, (os.cpu_count() or 1) if jobs == -1 else jobs, seed, progress)
    r.explore()
    r.learn()
    r.experiments()
    results = r.results
    results["seconds"]["total"] = sum(results["seconds"].values())
    results["cpu_stolen"]["total"] = stolen_share(r.counters[0], r.counters[-1])
    (folder / "results.json").write_text(json.dumps(results, indent=1, default=str) + "\n")
    report.write_reproduction_report(folder, results)
    return results


class _Reproduction:
    """One reproduction's stages, in order, each timed into ``results``."""

    def __init__(self, folder: Path, sizes: Sizes, workers: int | None, threads: int, seed: int,
                 progress: bool) -> None:
        from afford.bench.timing import cpu_counters
        from afford.resources import machine

        self.folder, self.sizes, self.workers, self.threads, self.seed = folder, sizes, workers, threads, seed
        self.progress = progress
        self.results: dict[str, Any] = {"sizes": asdict(sizes), "machine": machine(), "seconds": {},
                                        "cpu_stolen": {}}
        # On a virtual machine the hypervisor may run others on its cores: the share of CPU time it
        # took during each stage says how far the stage's seconds are this machine's own.
        self.counters = [cpu_counters()]
        self.complex_store = folder / "explore" / "complex.zarr"
        self.simple_store = folder / "explore" / "simple.zarr"
        self.model_dir = folder / "learning" / "model"

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        from afford.bench.timing import cpu_counters, stolen_share

        t0 = time.perf_counter()
        yield
        self.results["seconds"][name] = time.perf_counter() - t0
        self.counters.append(cpu_counters())
        self.results["cpu_stolen"][name] = stolen_share(self.counters[-2], self.counters[-1])
        if self.progress:
            print(f"[reproduce] {name}: {self.results['seconds'][name]:.0f} s", flush=True)

    def explore(self) -> None:
        from afford.exploration import EnvironmentConfig, TrialConfig, run_trials

        sizes, results = self.sizes, self.results
        with self.stage("complex exploration"):
            results["complex_exploration"] = run_trials(
                TrialConfig(EnvironmentConfig.complex()), sizes.complex_trials, seed=self.seed, out=self.complex_store,
                workers=self.workers, progress=self.progress).to_json()
        with self.stage("simple exploration"):
            results["simple_exploration"] = run_trials(
                TrialConfig.named("simple"), sizes.simple_trials, seed=self.seed, out=self.simple_store,
                workers=self.workers, progress=self.progress).to_json()

    def learn(self) -> None:
        from afford.exploration import Repository
        from afford.learning.runner import learn_repository
        from afford.report.learning import write_report

        sizes = self.sizes
        with self.stage("learning"):
            model, learning = learn_repository(Repository.open(self.complex_store), n_train=sizes.complex_train,
                                               n_jobs=self.threads, seed=self.seed, cv=sizes.cv,
                                               compare=sizes.compare, progress=self.progress, curve=sizes.curve,
                                               noise_trials=sizes.noise_trials)
            write_report(model, learning, self.folder / "learning")
            self.results["learning"] = learning

    def experiments(self) -> None:
        from afford.execution.evaluation import EVALUATION_SEEDS, evaluate
        from afford.execution.runner import navigate
        from afford.experiments import runner as experiments

        sizes, results, folder, model_dir = self.sizes, self.results, self.folder, self.model_dir
        progress, seed, threads = self.progress, self.seed, self.threads
        with self.stage("generalisation"):
            results["generalisation"] = experiments.generalisation(self.simple_store, folder / "generalisation",
                                                                   jobs=threads, seed=seed, progress=progress)
        with self.stage("systematic analyses"):
            results["systematic"] = experiments.systematic(model_dir, folder / "systematic",
                                                           size=sizes.systematic_size, progress=progress)
        with self.stage("navigation"):
            results["navigation"] = navigate(model_dir, "cluttered_room", sizes.navigation_steps,
                                             folder / "navigation", baseline=True, seed=seed, video=sizes.video,
                                             progress=progress)
        with self.stage("evaluation"):
            results["evaluation"] = evaluate(model_dir, EVALUATION_SEEDS[:sizes.evaluation_rooms],
                                             sizes.evaluation_steps, folder / "evaluation", workers=self.workers,
                                             progress=progress)
        with self.stage("apertures"):
            results["apertures"] = experiments.apertures(model_dir, folder / "apertures", progress=progress)
        with self.stage("body scaling"):
            results["body_scaling"] = experiments.body_scaling(
                folder / "body_scaling", list(sizes.body_scales), trials=sizes.body_trials, workers=self.workers,
                jobs=threads, seed=seed, progress=progress, stores={1.0: self.complex_store})  # Kurt3D's own trials
        with self.stage("3-D views"):
            results["views"] = report.write_views(folder, self.complex_store)


#: The names moved to afford.report.reproduction (reports report; this module runs), importable from here
#: for one more release, with a DeprecationWarning.
_MOVED = (
    "write_views", "summary", "report_markdown", "markdown_to_html", "write_reproduction_report", "stages_table",
    "systematic_table", "body_scaling_table", "apertures_sentence", "table_6_3", "generalisation_sentence",
)
__getattr__ = moved(__name__, dict.fromkeys(_MOVED, "afford.report.reproduction"))
