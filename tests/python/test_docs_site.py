"""The README a newcomer reads and the documentation site it leads to: the README is short and its
Python example runs as written, the pipeline picture names modules that exist, and the site builds
with warnings as errors, every link inside it lands, and its front page shows in a browser."""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import numpy as np
import pytest
from browser import near, screenshot

from afford import docs

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"

#: What a newcomer reads in five minutes (the issue "A house a newcomer can read in five minutes").
MAX_README_LINES = 200


def test_the_readme_is_short_and_says_what_afford_is_first() -> None:
    lines = README.read_text().splitlines()
    assert len(lines) <= MAX_README_LINES, f"README.md has {len(lines)} lines; at most {MAX_README_LINES}"
    first = next(line for line in lines[1:] if line.strip())
    assert first.startswith("afford is a simulated mobile robot that learns what its surroundings *afford* it")
    # The two commands come right after the first paragraph.
    text = README.read_text()
    assert text.index("./setup.sh demo") < text.index("## What it showed")
    # Every link of the README to a page of the checkout names a file that exists.
    for target in re.findall(r"\]\(([^)#\s]+)", text):
        if not urlsplit(target).scheme:
            assert (ROOT / target).exists(), f"README.md links to {target}, which does not exist"


def test_the_readme_example_runs_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The README's Python example, run as a user pastes it (from an empty folder): it explores,
    learns all seven behaviours, perceives the cluttered room and drives along it."""
    block = README.read_text().split("## From trials to driving, in Python", 1)[1]
    code = block.split("```python\n", 1)[1].split("```", 1)[0]
    assert len(code.splitlines()) <= 20
    monkeypatch.chdir(tmp_path)
    scope: dict[str, object] = {"__name__": "__readme__"}
    exec(compile(code, "README.md", "exec"), scope)  # noqa: S102 - the README's own example
    results = scope["results"]
    assert isinstance(results, dict)
    accuracy = {n: b["test_accuracy"] for n, b in results["behaviours"].items()}
    assert len(accuracy) == 7
    # 200 trials already learn something: every behaviour beats its majority class.
    for name, b in results["behaviours"].items():
        assert b["test_accuracy"] > b["majority_baseline"], (name, b["test_accuracy"], b["majority_baseline"])
    run = scope["run"]
    metrics = run.metrics()  # type: ignore[attr-defined]
    assert metrics["steps"] == 40 and metrics["along_m"] > 0.5, metrics
    assert (tmp_path / "data" / "quick.zarr").is_dir()


def test_the_pipeline_picture_names_modules_that_exist() -> None:
    assert [stage for stage, _, _ in docs.PIPELINE] == ["world", "scan", "features", "trials", "store",
                                                        "ReliefF + SVM", "model", "navigation"]
    for stage, _, homes in docs.PIPELINE:
        for where in homes:
            if "/" in where:
                assert (ROOT / where).is_file(), (stage, where)
                continue
            module, _, attr = where.rpartition(".")
            try:
                importlib.import_module(where)
            except ModuleNotFoundError:  # a function of a module: afford._core.scan
                assert hasattr(importlib.import_module(module), attr), (stage, where)


class _Links(HTMLParser):
    """Every href and src of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.targets: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for key, value in attrs:
            if key in ("href", "src") and value:
                self.targets.append(value)
            if key == "id" and value:
                self.ids.add(value)


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The documentation site, built from scratch with warnings as errors (as ./setup.sh docs does)."""
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run([sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-q", "-b", "html",
                           str(ROOT / "docs"), str(out)], capture_output=True, text=True, timeout=900,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert done.returncode == 0, done.stderr[-4000:]
    return out


def test_the_site_builds_and_every_internal_link_lands(site: Path) -> None:
    pages = sorted(site.rglob("*.html"))
    names = {p.relative_to(site).as_posix() for p in pages}
    # A page per stage of the pipeline, the reference pages, the notebooks and the API reference.
    for page in ["index.html", "guide/learning.html", "guide/execution.html", "guide/cli.html", "model-format.html",
                 "dataset-format.html", "guide/world-format.html", "notebooks/01_quickstart.html", "api/core.html",
                 "api/learning.html"]:
        assert page in names, page
    anchors: dict[Path, set[str]] = {}
    links: list[tuple[Path, str]] = []
    for page in pages:
        parser = _Links()
        parser.feed(page.read_text(errors="replace"))
        anchors[page.resolve()] = parser.ids
        links += [(page, t) for t in parser.targets]
    checked = 0
    for page, target in links:
        parts = urlsplit(target)
        if parts.scheme or target.startswith(("//", "mailto:", "data:")):
            continue
        path = (page.parent / unquote(parts.path)).resolve() if parts.path else page.resolve()
        assert path.exists(), f"{page.relative_to(site)} links to {target}, which the site does not hold"
        if parts.fragment and path.suffix == ".html":
            assert parts.fragment in anchors.get(path, set()), (page.relative_to(site), target)
        checked += 1
    assert checked > 500, checked
    # The generated tables came through, as the learning page's.
    assert "linear SVM (the thesis" in (site / "guide" / "learning.html").read_text()
    api = (site / "api" / "core.html").read_text()
    assert "perform" in api and "ScannerConfig" in api  # the C++ core's bindings, from their docstrings


def test_the_front_page_shows_in_a_browser(site: Path, tmp_path: Path) -> None:
    image = screenshot(site / "index.html", tmp_path / "front.png", size=(1280, 1600))
    # The pipeline picture is drawn: its boxes' fill and edge colours (afford.docs.draw_pipeline).
    assert near(image, "#e8f0fb", 6).sum() > 20_000
    assert near(image, "#2b5d9b", 30).sum() > 800
    # Text is drawn: dark pixels well spread over the page, not a blank or error page.
    ink = np.all(image < 90, axis=2)
    assert ink.sum() > 5_000 and np.count_nonzero(ink.any(axis=1)) > 100
