"""The README's generated blocks: every figure in a block between ``<!-- NAME:begin -->`` and
``<!-- NAME:end -->`` comes from a committed results file through the generator named here, so
that ``afford docs`` rewrites them and ``afford docs --check`` (and the tests) fail when a block
and its results disagree.

======================  ===================================================  ==========================
block                   results                                              generator
======================  ===================================================  ==========================
``bench``               ``bench/results/all.json`` (``afford bench all``)    afford.bench.table.markdown
``bench-details``       the same                                             each suite's format_result
``bench-learn``         ``bench/results/learn.json`` (``afford bench learn``)  afford.bench.learn.markdown
``bench-learn-references``  ``bench/results/learn-references.json`` (the same)  afford.bench.learn.references_markdown
``learning``            the shipped model ``python/afford/models/complex``     learning.runner.learning_table
``economy``             the same                                             learning.runner.economy_table
``diagnostics``         the same                                             learning.runner.diagnostics_table
``evaluation``          ``docs/results/evaluation.json`` (``afford evaluate``)  evaluation_report.evaluation_table
``evaluation-random``   ``docs/results/evaluation-random.json`` (``--random 20``)  the same
``evaluation-tuning``   ``docs/results/evaluation-tuning/*.json`` (``--seeds``)  evaluation_report.tuning_table
``systematic``          ``docs/reproduction/results.json`` (``afford reproduce``)  reproduce.systematic_table
``apertures``           the same                                             reproduce.apertures_sentence
``body-scaling``        the same                                             reproduce.body_scaling_table
``reproduce-stages``    the same                                             reproduce.stages_table
``table-6-3``           the same                                             reproduce.table_6_3
``generalisation``      the same                                             reproduce.generalisation_sentence
``table-5-1``           ``docs/results/behaviours.json`` (``afford behaviours``)  demo.markdown_table
``bench-view``          ``bench/results/view.json`` (``afford bench view``)   bench.view.markdown
======================  ===================================================  ==========================

``afford docs`` also draws the README's pictures of the shipped model (docs/images/): its relevant
grids (Figure 6.5), its tau curves and move-forward's grids over a scan of the complex arena.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from afford.bench.table import block, replace_block


def _bench_all(root: Path) -> str:
    from afford.bench import table

    return table.markdown(json.loads((root / "bench" / "results" / "all.json").read_text()))


def _bench_learn(root: Path) -> str:
    from afford.bench import learn

    return learn.markdown(json.loads((root / "bench" / "results" / "learn.json").read_text()))


def _bench_learn_references(root: Path) -> str:
    from afford.bench import learn

    return learn.references_markdown(json.loads((root / "bench" / "results" / "learn-references.json").read_text()))


@functools.lru_cache(maxsize=2)
def _shipped(root: Path) -> Any:
    """The shipped model of a checkout, loaded once (the blocks and the pictures only read it)."""
    from afford.learning import AffordanceModel

    return AffordanceModel.load(root / "python" / "afford" / "models" / "complex")


def _bench_kernels(root: Path) -> str:
    from afford.bench.kernels import markdown

    return markdown(json.loads((root / "bench" / "results" / "kernels.json").read_text()))


def _learning(root: Path) -> str:
    from afford.learning.runner import learning_table

    alone = root / "docs" / "results" / "learn-no-mirror.json"
    return learning_table(_shipped(root), json.loads(alone.read_text()) if alone.exists() else None)


def _economy(root: Path) -> str:
    from afford.learning.runner import economy_table

    return economy_table(_shipped(root))


def _diagnostics(root: Path) -> str:
    from afford.learning.runner import diagnostics_table

    return diagnostics_table(_shipped(root))


def _behaviours(root: Path) -> str:
    from afford.demo import markdown_table

    return markdown_table(json.loads((root / "docs" / "results" / "behaviours.json").read_text())["behaviours"])


def _evaluation(name: str) -> Callable[[Path], str]:
    def generate(root: Path) -> str:
        from afford.execution.evaluation_report import evaluation_table

        return evaluation_table(json.loads((root / "docs" / "results" / f"{name}.json").read_text()))

    return generate


def _evaluation_tuning(root: Path) -> str:
    from afford.execution.evaluation_report import tuning_table

    folder = root / "docs" / "results" / "evaluation-tuning"
    return tuning_table([json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))])


def _reproduction(make: str) -> Callable[[Path], str]:
    def generate(root: Path) -> str:
        from afford import reproduce

        results = json.loads((root / "docs" / "reproduction" / "results.json").read_text())
        text: str = getattr(reproduce, make)(results)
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


def _bench_view(root: Path) -> str:
    from afford.bench import view

    return view.markdown(json.loads((root / "bench" / "results" / "view.json").read_text()))


BLOCKS: dict[str, Callable[[Path], str]] = {"bench-view": _bench_view, "bench": _bench_all,
                                            "bench-details": _bench_details,
                                            "bench-learn": _bench_learn,
                                            "bench-learn-references": _bench_learn_references,
                                            "bench-kernels": _bench_kernels,
                                            "learning": _learning, "economy": _economy,
                                            "diagnostics": _diagnostics, "evaluation": _evaluation("evaluation"),
                                            "evaluation-random": _evaluation("evaluation-random"),
                                            "evaluation-tuning": _evaluation_tuning,
                                            "systematic": _reproduction("systematic_table"),
                                            "apertures": _reproduction("apertures_sentence"),
                                            "body-scaling": _reproduction("body_scaling_table"),
                                            "reproduce-stages": _reproduction("stages_table"),
                                            "table-6-3": _reproduction("table_6_3"), "table-5-1": _behaviours,
                                            "generalisation": _reproduction("generalisation_sentence")}


def draw_pictures(root: Path) -> list[Path]:
    """The shipped model's pictures in root/docs/images."""
    from afford._core import ScannerConfig
    from afford.learning.runner import save_relevant_grids, save_tau_curves
    from afford.range_images import save_grid_overlay
    from afford.worlds import load_world

    model, images = _shipped(root), root / "docs" / "images"
    image = load_world("complex_arena").robot.scan(ScannerConfig())
    return [save_relevant_grids(model, images / "relevant_grids_complex.png"),
            save_tau_curves(model, images / "tau_curves_complex.png"),
            save_grid_overlay(image, model.relevant_grids("move-forward"), images / "grids_move_forward_learned.png")]


def markers(name: str) -> tuple[str, str]:
    return f"<!-- {name}:begin -->", f"<!-- {name}:end -->"


def stale(readme: str | Path = "README.md") -> list[str]:
    """The blocks of the README (in a source checkout: its folder holds bench/ and python/) that
    differ from what their results generate."""
    path = Path(readme)
    return [name for name, make in BLOCKS.items() if block(path, *markers(name)) != make(path.parent)]


def regenerate(readme: str | Path = "README.md", pictures: bool = True) -> list[str]:
    """Rewrites every block from its results, and draws the pictures; returns the names of the
    blocks that changed."""
    path = Path(readme)
    changed = stale(path)
    for name in changed:
        replace_block(path, *markers(name), BLOCKS[name](path.parent))
    if pictures:
        draw_pictures(path.parent)
    return changed
