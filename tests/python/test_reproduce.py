"""`afford reproduce --quick`: every stage runs, and the report stands each result beside the
thesis's number with the difference, in markdown and in HTML with the figures embedded."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from afford.cli import main
from afford.exploration import Repository


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("reproduction")
    assert main(["reproduce", "--quick", "--quiet", "--workers", "2", "--out", str(out),
                 "--json", str(out / "times.json")]) == 0
    return out


def test_every_stage_ran_and_was_timed(reproduction: Path) -> None:
    r = json.loads((reproduction / "results.json").read_text())
    stages = ["complex exploration", "simple exploration", "learning", "generalisation", "systematic analyses",
              "navigation", "evaluation", "apertures", "body scaling", "3-D views"]
    assert list(r["seconds"]) == stages + ["total"]
    assert r["seconds"]["total"] == pytest.approx(sum(r["seconds"][s] for s in stages))
    assert json.loads((reproduction / "times.json").read_text())["seconds"] == r["seconds"]
    # The hypervisor's share of the CPU time beside each stage's seconds (Linux's /proc/stat).
    assert list(r["cpu_stolen"]) == stages + ["total"]
    assert all(v is None or 0.0 <= v <= 1.0 for v in r["cpu_stolen"].values())
    for folder in ("learning/model", "generalisation", "systematic", "navigation", "evaluation", "apertures",
                   "body_scaling"):
        assert (reproduction / folder).is_dir(), folder
    # The 3-D views the report links: one offline file each, the run's slider over its control steps.
    assert r["views"] == {"navigation": "views/navigation.html", "trial": "views/trial-0.html"}
    replay = json.loads((reproduction / "navigation" / "replay.json").read_text())
    assert len(replay["runs"][0]["steps"]) == r["sizes"]["navigation_steps"]
    for view in r["views"].values():
        text = (reproduction / view).read_text()
        assert "<script src=" not in text and len(text) > 1_000_000
    assert len(Repository.open(reproduction / "explore" / "complex.zarr")) == r["sizes"]["complex_trials"]


def test_the_report_stands_results_beside_the_thesis(reproduction: Path) -> None:
    md = (reproduction / "report.md").read_text()
    for heading in ("Exploration (Tables 6.1 and 6.3)", "Learning (Figure 6.2, Table 6.2)",
                    "Generalisation (Table 6.4)", "Systematic analyses",
                    "Navigation in the cluttered room (Figure 6.13)",
                    "Rooms never seen (beyond the thesis): a patrol beside the baseline and the oracle",
                    "Apertures (Figure 6.17)", "Body scaling"):
        assert f"## {heading}" in md, heading
    # Table 6.3's rows hold the store's own rates beside the thesis's, with the difference.
    repo = Repository.open(reproduction / "explore" / "simple.zarr")
    cats = np.asarray(repo.array("categories")[:])
    forward = np.asarray(repo.array("success")[:, repo.behaviour_index("move-forward")])
    rate = forward[cats == "lying-cylinder"].mean()
    assert f"| lying-cylinder | {100 * rate:.1f}% | 53.0% | {100 * (rate - 0.53):+.1f} pt |" in md
    assert "| move-forward |" in md and "94.0%" in md and "76.6%" in md
    # Every figure the markdown names exists, and the HTML embeds each one.
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(figures) >= 12 and all((reproduction / f).is_file() for f in figures)
    page = (reproduction / "report.html").read_text()
    assert page.count("data:image/png;base64,") == len(figures) and "missing figure" not in page
    assert "<table>" in page and "<h2>Body scaling (beyond the thesis)</h2>" in page
    assert "`views/navigation.html` (the navigation run under a time slider)" in md


def test_the_demo_runs_the_quick_pipeline_and_summarises_it(reproduction: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    # Into the reproduction's folder: its stores are resumed, every later stage runs again.
    assert main(["demo", "--out", str(reproduction), "--json", str(reproduction / "demo.json")]) == 0
    text = capsys.readouterr().out
    r = json.loads((reproduction / "results.json").read_text())
    mf = r["learning"]["behaviours"]["move-forward"]
    assert "turn-sharp-right" in text  # the seven behaviours come first
    assert f"kept {mf['n_relevant']} for move-forward and predicts it {100 * mf['test_accuracy']:.1f}% right" in text
    assert f"in the cluttered room it got {r['navigation']['progress_m']:.1f} m along" in text
    assert str(reproduction / "report.html") in text
    assert f"In 3-D, in any browser: {reproduction / 'views' / 'navigation.html'}" in text  # how to open the views
    assert json.loads((reproduction / "demo.json").read_text())["reproduction"]["out"] == str(reproduction)


def test_cpu_time_taken_by_the_hypervisor_from_proc_stat() -> None:
    from afford.bench.timing import cpu_counters, stolen_share

    # user nice system idle iowait irq softirq steal guest guest_nice (clock ticks)
    before = cpu_counters("cpu  1000 10 200 5000 30 0 20 740 0 0")
    after = cpu_counters("cpu  1600 10 260 5100 30 0 20 1040 0 0")
    assert before == (740, 7000) and after == (1040, 8060)
    assert stolen_share(before, after) == pytest.approx(300 / 1060)
    assert cpu_counters("intr 1 2 3") is None and stolen_share(None, after) is None

