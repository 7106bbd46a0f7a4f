"""The Examples sections of afford's docstrings run as written (numpydoc's form, doctest's rules):
every module under python/afford whose docstrings hold one."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "python" / "afford"
WITH_EXAMPLES = sorted(p for p in ROOT.rglob("*.py") if ">>> " in p.read_text(encoding="utf-8"))


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def test_the_learners_and_the_model_have_examples() -> None:
    names = {module_name(p) for p in WITH_EXAMPLES}
    assert {"afford", "afford.learning.classifier", "afford.learning.learner", "afford.learning.relieff",
            "afford.learning.model", "afford.resources"} <= names


@pytest.mark.parametrize("path", WITH_EXAMPLES, ids=module_name)
def test_the_examples_run(path: Path) -> None:
    module = importlib.import_module(module_name(path))
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = [t for t in finder.find(module) if t.examples]
    assert tests, f"{path}: no example found though the file holds '>>> '"
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{module.__name__}: {result.failed} of {result.attempted} examples failed (above)"
