"""The generated blocks of the README and the documentation site: every figure in a block
between ``<!-- NAME:begin -->`` and ``<!-- NAME:end -->`` comes from a committed results file
through the generator named here, so that ``afford docs`` rewrites them and ``afford docs
--check`` (and the tests) fail when a block and its results disagree.

======================  ===================================================  ==========================
block                   results                                              generator
======================  ===================================================  ==========================
``bench``               ``bench/results/all.json`` (``afford bench all``)    afford.bench.table.markdown
``bench-details``       the same                                             each suite's format_result
``bench-learn``         ``bench/results/learn.json`` (``afford bench learn``)  afford.bench.learn.markdown
``bench-learn-references``  ``bench/results/learn-references.json`` (the same)  afford.bench.learn.references_markdown
``bench-relieff-sampling``  ``bench/results/relieff-sampling.json``            afford.bench.relieff_sampling.markdown
``bench-nystroem``      ``bench/results/nystroem.json``                      afford.bench.nystroem.markdown
``bench-curve``         ``bench/results/curve.json`` (``afford bench curve``)  afford.bench.curve.markdown
``bench-curve-s7150``   ``bench/results/curve-s7150.json`` (the same, another store)  the same
``bench-network``       ``bench/results/network-*.json`` (``afford bench network``)  afford.bench.network.markdown
``bench-network-clean``  ``bench/results/network-clean-*.json`` (``--outcome clean``)  the same
``learning``            the shipped model ``python/afford/models/complex``     report.learning.learning_table
``learning-room``       ``docs/results/learn-room.json`` (a model's info)     report.learning.info_learning_table
``learning-10k``        ``docs/results/learn-10k-s7010.json`` (the same)      the same
``learning-8k``         ``docs/results/learn-8k-s2026.json`` (the same)       the same
``learning-50k``        ``docs/results/learn-50k-s7050.json`` (the same, and the run's time)  docs._learning_run
``economy``             the same                                             report.learning.economy_table
``diagnostics``         the same                                             report.learning.diagnostics_table
``evaluation``          ``docs/results/evaluation.json`` (``afford evaluate``)  report.evaluation.evaluation_table
``evaluation-random``   ``docs/results/evaluation-random.json`` (``--random 20``)  the same
``evaluation-room``     ``docs/results/evaluation-room.json`` (model of rooms)  report.evaluation.evaluation_table
``evaluation-random-room``  ``docs/results/evaluation-random-room.json``  the same
``evaluation-models``   each model's evaluations (MODEL_EVALUATIONS)        report.evaluation.models_table
``evaluation-tuning``   ``docs/results/evaluation-tuning/*.json`` (``--seeds``)  report.evaluation.tuning_table
``systematic``          ``docs/reproduction/results.json`` (``afford reproduce``)  report.reproduction.systematic_table
``apertures``           the same                                             report.reproduction.apertures_sentence
``body-scaling``        the same                                             report.reproduction.body_scaling_table
``reproduce-stages``    the same                                             report.reproduction.stages_table
``table-6-3``           the same                                             report.reproduction.table_6_3
``generalisation``      the same                                             report.reproduction.generalisation_sentence
``table-5-1``           ``docs/results/behaviours.json`` (``afford behaviours``)  demo.markdown_table
``bench-view``          ``bench/results/view.json`` (``afford bench view``)   bench.view.markdown
``headline``            the shipped model, the reproduction, the evaluation  docs._headline
======================  ===================================================  ==========================

Each block lives on one page (:func:`home` finds it): ``headline`` in the README, the others on
the user guide's pages (docs/guide/). ``afford docs`` also draws the pipeline (PIPELINE) and the
pictures of the shipped model (docs/images/): its relevant grids (Figure 6.5), its tau curves and
move-forward's grids over a scan of the complex arena.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from afford.bench.table import block, replace_block


def _bench_suite(module: str, results: str, generator: str = "markdown") -> Callable[[Path], str]:
    """A bench suite's table: afford.bench.MODULE's GENERATOR of bench/results/RESULTS.json."""
    def generate(root: Path) -> str:
        import importlib

        made = getattr(importlib.import_module(f"afford.bench.{module}"), generator)
        return str(made(json.loads((root / "bench" / "results" / f"{results}.json").read_text())))

    return generate


#: The grid network's runs, each on a model's split (afford bench network --json), in the block's order.
NETWORK_RUNS = ("network-2k", "network-2k-s7250", "network-2k-s7350", "network-8k", "network-8k-s7150", "network-48k")
#: The runs of networks of the clean outcome (afford bench network --outcome clean --json), in their block's order.
CLEAN_NETWORK_RUNS = ("network-clean-48k",)


def _bench_network(runs: Sequence[str]) -> Callable[[Path], str]:
    def block(root: Path) -> str:
        from afford.bench import network

        paths = [f"bench/results/{name}.json" for name in runs]
        return network.markdown([json.loads((root / p).read_text()) for p in paths], paths)
    return block


@functools.lru_cache(maxsize=2)
def _shipped(root: Path) -> Any:
    """The shipped model of a checkout, loaded once (the blocks and the pictures only read it)."""
    from afford.learning import AffordanceModel

    return AffordanceModel.load(root / "python" / "afford" / "models" / "complex")


def _learning(root: Path) -> str:
    from afford.report.learning import learning_table

    alone = root / "docs" / "results" / "learn-no-mirror.json"
    return learning_table(_shipped(root), json.loads(alone.read_text()) if alone.exists() else None)


def _learning_info(name: str) -> Callable[[Path], str]:
    """The learning table of a model that is not shipped, from its info kept in docs/results/NAME.json."""
    def generate(root: Path) -> str:
        from afford.report.learning import info_learning_table

        return info_learning_table(json.loads((root / "docs" / "results" / f"{name}.json").read_text())["info"])

    return generate


def _bench_curve(name: str) -> Callable[[Path], str]:
    """The learning curve's table, from bench/results/NAME.json."""
    def generate(root: Path) -> str:
        from afford.bench import curve

        results = f"bench/results/{name}.json"
        return curve.markdown(json.loads((root / results).read_text()), results)

    return generate


def _learning_run(name: str) -> Callable[[Path], str]:
    """The learning table of a model that is not shipped (as _learning_info), and the run's time,
    peak memory and reads of the store, from docs/results/NAME.json."""
    def generate(root: Path) -> str:
        from afford.report.learning import info_learning_table, run_sentence

        kept = json.loads((root / "docs" / "results" / f"{name}.json").read_text())
        return info_learning_table(kept["info"]) + "\n\n" + run_sentence(kept["run"])

    return generate


def _shipped_table(name: str) -> Callable[[Path], str]:
    """afford.report.learning's table NAME of the shipped model."""
    def generate(root: Path) -> str:
        from afford.report import learning

        return str(getattr(learning, name)(_shipped(root)))

    return generate


def _behaviours(root: Path) -> str:
    from afford.demo import markdown_table

    return markdown_table(json.loads((root / "docs" / "results" / "behaviours.json").read_text())["behaviours"])


def _evaluation(name: str) -> Callable[[Path], str]:
    def generate(root: Path) -> str:
        from afford.report.evaluation import evaluation_table

        return evaluation_table(json.loads((root / "docs" / "results" / f"{name}.json").read_text()))

    return generate


#: The evaluations of each model the learned policy drove with, in the same rooms: (results in
#: docs/results/, the model's info: a docs/results/ file keeping it, or None for the shipped model).
MODEL_EVALUATIONS = tuple((f"evaluation{rooms}{which}", kept) for rooms in ("", "-random") for which, kept in (
    ("", None), ("-tc0", None), ("-svm", None), ("-online", None), ("-8k", "learn-8k-s2026"), ("-networks", None)))


def _evaluation_models(root: Path) -> str:
    from afford.execution import load_networks
    from afford.report.evaluation import models_table

    results, runs = root / "docs" / "results", []
    for name, kept in MODEL_EVALUATIONS:
        info = json.loads((results / f"{kept}.json").read_text())["info"] if kept else _shipped(root).info
        r = json.loads((results / f"{name}.json").read_text())
        n = r.get("networks")
        trials = load_networks(root / n if (root / n).is_dir() else n)[0].info["trials"] if n else 0
        nets = f", success from the grid networks `{n}` of {trials:,} training trials" if n else ""
        clean = r.get("clean_networks")
        nets += f", staying clean from its {clean['count']} clean network(s) of {clean['trials']:,}" if clean else ""
        runs.append((f"{'`complex`' if kept is None else 'not shipped'}: {info['results']['train']:,} training trials "
                     f"of {info['store_run']['n_trials']:,}{nets}", r))
    return models_table(runs)


def _criterion(root: Path) -> str:
    from afford.report.experiments import criterion_markdown

    return criterion_markdown(json.loads((root / "docs" / "results" / "criterion.json").read_text()))


def _evaluation_tuning(root: Path) -> str:
    from afford.report.evaluation import tuning_table

    folder = root / "docs" / "results" / "evaluation-tuning"
    return tuning_table([json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))])


def _reproduction(make: str) -> Callable[[Path], str]:
    def generate(root: Path) -> str:
        from afford.report import reproduction

        results = json.loads((root / "docs" / "reproduction" / "results.json").read_text())
        text: str = getattr(reproduction, make)(results)
        return text

    return generate


def _bench_details(root: Path) -> str:
    """Each suite's own summary (what ``afford bench SUITE`` prints), from the same results."""
    from afford.bench import explore, features, physics, relieff, scan

    r = json.loads((root / "bench" / "results" / "all.json").read_text())
    parts = [mod.format_result(r[name]) for name, mod in (("physics", physics), ("scan", scan),
                                                           ("features", features), ("explore", explore),
                                                           ("relieff", relieff)) if name in r]
    return "```text\n" + "\n\n".join(parts) + "\n```"


def _curve_row(root: Path) -> tuple[str, str, str]:
    """The headline's row of the learning curve: the kernel's mean (move-forward) held-out accuracy
    at its smallest, a middle and its largest training size."""
    from afford import thesis
    from afford.bench import curve

    r = json.loads((root / "bench" / "results" / "curve.json").read_text())
    sizes = r["sizes"]
    shown = [sizes[0], sizes[len(sizes) // 2], sizes[-1]]
    return (" / ".join(f"{s['n_train']:,}" for s in shown) + " training trials, the same "
            f"{r['n_test']:,} held out: mean held-out accuracy (move-forward), RBF SVM (`afford bench curve`)",
            " / ".join(f"{curve.means(s, 'rbf'):.1%} ({s['accuracy']['rbf']['move-forward']:.1%})" for s in shown),
            f"~{thesis.ACCURACY:.0%} at 2,000")


def _network_row(root: Path) -> tuple[str, str, str]:
    """The headline's row of the grid networks: each committed run's ensemble beside its SVM."""
    runs = [json.loads((root / "bench" / "results" / f"{n}.json").read_text()) for n in NETWORK_RUNS]
    # A run that predates store_run_seed shares its store (the same path) with one that records it.
    seeds = {r["store"]: r["store_run_seed"] for r in runs if r.get("store_run_seed")}
    return ("grid networks on the same trials as the kernel SVM (`afford bench network`), mean held-out accuracy: "
            + " / ".join(f"{r['n_train']:,}" + (f" (store of seed {seeds[r['store']]})" if r["store"] in seeds
                                                 else "") for r in runs) + " training trials",
            " / ".join(f"{r['ensembles'][-1]['test_accuracy']['mean']:.1%} ({len(r['seeds'])} network"
                       f"{'s' * (len(r['seeds']) > 1)}; SVM {r['svm']['mean']:.1%})" for r in runs), "-")


def _headline(root: Path) -> str:
    """The README's one table of results: the shipped model's perception, its economy and the
    evaluation's rooms, beside the thesis's figures (afford.thesis), from the committed results."""
    import numpy as np

    from afford import thesis
    from afford.report.evaluation import headline_rows

    model = _shipped(root)
    r = model.info["results"]["behaviours"]
    accs = [b["test_accuracy"] for b in r.values()]
    linear = [b["linear"]["test_accuracy"] for b in r.values() if "linear" in b]
    shares = [b["share_of_features"] for b in r.values()]
    e = model.perceptual_economy("move-forward")
    repro = json.loads((root / "docs" / "reproduction" / "results.json").read_text())
    lying = repro["simple_exploration"]["by_category"]["lying-cylinder"]["move_forward_success"]
    ev = json.loads((root / "docs" / "results" / "evaluation.json").read_text())
    criterion = json.loads((root / "docs" / "results" / "criterion.json").read_text())
    fr = criterion["fractions"]

    def spread(key: str) -> str:  # the lowest and highest of the fractions' means
        values = [f[key] for f in fr]
        return f"{min(values):.1%}–{max(values):.1%}"

    rows = [
        (f"held-out accuracy, mean of the seven behaviours ({model.info['results']['train']:,} training, "
         f"{model.info['results']['test']:,} held-out trials)",
         f"{np.mean(accs):.1%}" + (f" (linear SVM {np.mean(linear):.1%})" if linear else ""),
         f"~{thesis.ACCURACY:.0%}"),
        _curve_row(root), _network_row(root),
        (f"the success criterion moved from {fr[0]['fraction']:g} to {fr[-1]['fraction']:g} of the free-space "
         f"displacement: held-out accuracy (balanced accuracy), {criterion['train']:,} training trials "
         f"(`afford experiment criterion`)",
         f"{spread('mean_accuracy')} ({spread('mean_balanced_accuracy')})", "0.8 only"),
        ("relevant features per behaviour, at most", f"{max(shares):.2%}", f"{thesis.MAX_SHARE:.1%}"),
        ("move-forward's perception saved: scan rows / grids / features",
         f"{e['scan_saved']:.1%} / {e['grids_saved']:.1%} / {e['features_saved']:.1%}",
         " / ".join(f"{thesis.ECONOMY[k]:.1%}" for k in ("scan_saved", "grids_saved", "features_saved"))),
        ("move-forward's success against a lying cylinder (Table 6.3)", f"{lying:.1%}",
         f"{thesis.TABLE_6_3['lying-cylinder']:.0%}"),
        *headline_rows(ev),
    ]
    lines = ["| | afford | thesis |", "| --- | --- | --- |"] + [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines) + ("\n\n*From the shipped model `complex` (its learning results), "
                               "`bench/results/curve.json`, `bench/results/network-*.json`, "
                               "`docs/reproduction/results.json`, `docs/results/criterion.json` and "
                               "`docs/results/evaluation.json`; the oracle is the learned policy given perfect "
                               "perception.*")


#: Every generated block, by name: the function that writes it from a checkout's committed results.
BLOCKS: dict[str, Callable[[Path], str]] = {
    "headline": _headline, "bench-view": _bench_suite("view", "view"), "bench": _bench_suite("table", "all"),
    "bench-details": _bench_details, "bench-learn": _bench_suite("learn", "learn"),
    "bench-learn-references": _bench_suite("learn", "learn-references", "references_markdown"),
    "bench-kernels": _bench_suite("kernels", "kernels"),
    "bench-relieff-sampling": _bench_suite("relieff_sampling", "relieff-sampling"),
    "bench-network": _bench_network(NETWORK_RUNS), "bench-network-clean": _bench_network(CLEAN_NETWORK_RUNS),
    "bench-nystroem": _bench_suite("nystroem", "nystroem"), "bench-curve": _bench_curve("curve"),
    "bench-curve-s7150": _bench_curve("curve-s7150"),
    "learning": _learning, "learning-room": _learning_info("learn-room"),
    "learning-10k": _learning_info("learn-10k-s7010"), "learning-8k": _learning_info("learn-8k-s2026"),
    "learning-50k": _learning_run("learn-50k-s7050"),
    "economy": _shipped_table("economy_table"), "diagnostics": _shipped_table("diagnostics_table"),
    "evaluation": _evaluation("evaluation"), "evaluation-models": _evaluation_models,
    "evaluation-random": _evaluation("evaluation-random"), "evaluation-room": _evaluation("evaluation-room"),
    "evaluation-random-room": _evaluation("evaluation-random-room"), "evaluation-tuning": _evaluation_tuning,
    **{n: _evaluation(n) for n in ("evaluation-physics-turns", "evaluation-random-physics-turns")},
    "systematic": _reproduction("systematic_table"), "apertures": _reproduction("apertures_sentence"),
    "body-scaling": _reproduction("body_scaling_table"), "reproduce-stages": _reproduction("stages_table"),
    "table-6-3": _reproduction("table_6_3"), "table-5-1": _behaviours,
    "generalisation": _reproduction("generalisation_sentence"), "criterion": _criterion}


def draw_pictures(root: Path) -> list[Path]:
    """The shipped model's pictures, and the criterion experiment's and the learning curve's from
    their committed results, in root/docs/images."""
    from afford._core import ScannerConfig
    from afford.bench.curve import save_picture as save_curve_picture
    from afford.perception.range_images import save_grid_overlay
    from afford.report.experiments import save_criterion_picture
    from afford.report.learning import save_relevant_grids, save_tau_curves
    from afford.worlds import load_world

    model, images = _shipped(root), root / "docs" / "images"
    image = load_world("complex_arena").robot.scan(ScannerConfig())
    criterion = json.loads((root / "docs" / "results" / "criterion.json").read_text())
    learning_curve, check = (json.loads((root / "bench" / "results" / f"{n}.json").read_text())
                             for n in ("curve", "curve-s7150"))
    return [draw_pipeline(images / "pipeline.png"), save_relevant_grids(model, images / "relevant_grids_complex.png"),
            save_criterion_picture(images / "criterion.png", criterion),
            save_curve_picture(images / "learning_curve.png", learning_curve, check, [json.loads(
                (root / "bench" / "results" / f"{n}.json").read_text()) for n in NETWORK_RUNS]),
            save_tau_curves(model, images / "tau_curves_complex.png"),
            save_grid_overlay(image, model.relevant_grids("move-forward"), images / "grids_move_forward_learned.png")]


def markers(name: str) -> tuple[str, str]:
    return f"<!-- {name}:begin -->", f"<!-- {name}:end -->"


def pages(root: str | Path) -> list[Path]:
    """The pages of a source checkout that may hold generated blocks: README.md and the
    documentation site's Markdown pages (docs/, docs/guide/; not the reproduction's own report,
    which afford reproduce writes whole)."""
    root = Path(root)
    docs = root / "docs"
    return [root / "README.md", *sorted(docs.glob("*.md")), *sorted((docs / "guide").glob("*.md"))]


def home(root: str | Path, name: str) -> Path:
    """The one page of the checkout that holds block ``name`` (its markers each on a line of their
    own; a page that only names them, as docs/index.md's include of the README's headline does,
    does not hold it).

    Raises
    ------
    ValueError
        When no page holds it, or more than one does.
    """
    begin, end = markers(name)
    found = [p for p in pages(root) if p.exists() and {begin, end} <= set(p.read_text().splitlines())]
    if len(found) != 1:
        where = ", ".join(str(p) for p in found) or "no page"
        raise ValueError(f"block {name!r} ({begin} ... {end}) must be on exactly one page of {root}: found {where}")
    return found[0]


def write_block(readme: str | Path, name: str, body: str) -> Path:
    """Writes ``body`` into block ``name`` wherever in the checkout of ``readme`` it lives."""
    return replace_block(home(Path(readme).parent, name), *markers(name), body)


def stale(readme: str | Path = "README.md") -> list[str]:
    """The blocks of the README and the documentation (in a source checkout: the README's folder
    holds bench/, docs/ and python/) that differ from what their results generate."""
    root = Path(readme).parent
    return [name for name, make in BLOCKS.items() if block(home(root, name), *markers(name)) != make(root)]


def regenerate(readme: str | Path = "README.md", pictures: bool = True) -> list[str]:
    """Rewrites every block from its results, and draws the pictures; returns the names of the
    blocks that changed."""
    changed = stale(readme)
    for name in changed:
        write_block(readme, name, BLOCKS[name](Path(readme).parent))
    if pictures:
        draw_pictures(Path(readme).parent)
    return changed

#: The pipeline the README's picture draws: each stage, what it makes, and the modules it lives in
#: (a test checks that each is there).
PIPELINE: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("world", "ODE, Kurt3D, objects from XML", ("afford.worlds", "cpp/src/world.cpp", "cpp/src/robot.cpp")),
    ("scan", "720 x 720 ranges by ray casting", ("afford._core.scan", "cpp/src/scanner.cpp")),
    ("features", "35,100 per scan, 30 x 30 grids", ("afford._core.extract_features", "cpp/src/features.cpp")),
    ("trials", "scan, then try all seven behaviours", ("afford.exploration.trial", "afford.exploration.runner")),
    ("store", "Zarr, digests, crash-safe", ("afford.exploration.repository",)),
    ("ReliefF + SVM", "relevant features, tau, C, kernel", ("afford.learning.relieff", "afford.learning.search")),
    ("model", "JSON + npz, no pickle", ("afford.learning.model",)),
    ("navigation", "afforded behaviours, the patrol", ("afford.execution.navigator", "afford.execution.policies")),
)


def draw_pipeline(path: str | Path) -> Path:
    """The pipeline (PIPELINE) as a picture: one box per stage, in two rows of four, with the
    modules each lives in."""
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    from afford.pictures.figures import save_figure, subplots

    fig, ax = subplots(figsize=(12.0, 4.6), dpi=110)
    ax.set_xlim(0, 4)
    ax.set_ylim(0, 2)
    ax.axis("off")
    w, h = 0.86, 0.74  # box size in axis units (a column is 1 wide, a row 1 high)
    centres = [(i + 0.5, 1.5) for i in range(4)] + [(3.5 - i, 0.5) for i in range(4)]  # a U: left to right, back
    for (stage, what, homes), (x, y) in zip(PIPELINE, centres, strict=True):
        ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02",
                                    facecolor="#e8f0fb", edgecolor="#2b5d9b", linewidth=1.4))
        ax.text(x, y + 0.22, stage, ha="center", va="center", fontsize=13, weight="bold", color="#1b3a61")
        ax.text(x, y + 0.05, what, ha="center", va="center", fontsize=8.5)
        ax.text(x, y - 0.18, "\n".join(homes), ha="center", va="center", fontsize=7.5, family="monospace",
                color="#444444")
    for (x0, y0), (x1, y1) in zip(centres, centres[1:], strict=False):
        if y0 == y1:  # along a row
            step = 1 if x1 > x0 else -1
            a, b = (x0 + step * w / 2, y0), (x1 - step * w / 2, y1)
        else:  # down the right-hand side
            a, b = (x0, y0 - h / 2), (x1, y1 + h / 2)
        ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=16, color="#2b5d9b", linewidth=1.4))
    fig.tight_layout()
    return save_figure(fig, path)
