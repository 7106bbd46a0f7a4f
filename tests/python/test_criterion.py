"""The success criterion's experiment (afford.experiments.criterion): relabelling by the physics'
displacements, the full simulation of what a shortcut cut short, and the learning of each labelling."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from afford._core import RobotDescription
from afford.cli import main
from afford.experiments import criterion as c
from afford.exploration import EnvironmentConfig, Repository, TrialConfig, run_trials

TRIALS = 60


@pytest.fixture(scope="module")
def stores(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The same 60 complex trials (seed 31) explored with the physics shortcuts and without."""
    folder = tmp_path_factory.mktemp("criterion")
    out = []
    for name, shortcuts in (("short", True), ("full", False)):
        store = folder / f"{name}.zarr"
        run_trials(TrialConfig(EnvironmentConfig.complex(), shortcuts=shortcuts), TRIALS, seed=31, out=store,
                   workers=2, chunk=16, progress=False)
        out.append(store)
    return out[0], out[1]


def test_the_cut_outcomes_simulated_again_are_the_full_simulations_own(stores: tuple[Path, Path]) -> None:
    """Where a shortcut cut an outcome short, its displacement simulated again in full is the one
    the store explored without shortcuts recorded for the same trial (float32 there). Elsewhere it
    is the shortcut store's own, which the shortcuts that cut nothing (sleeping objects, the
    free-space run's leading steps) leave within millimetres of the full simulation's, with the
    same label. A store without shortcuts needs no simulation at all."""
    short, full = Repository.open(stores[0]), Repository.open(stores[1])
    idx = np.arange(TRIALS)
    lon, lat, cut = c.full_displacements(short, idx, workers=2, progress=False)
    assert 0 < cut.sum() < cut.size  # the shortcuts did cut some outcomes, not all
    ref_lon, ref_lat = full.read("longitudinal", idx), full.read("lateral", idx)
    np.testing.assert_allclose(lon[cut], ref_lon[cut], atol=1e-6)
    np.testing.assert_allclose(lat[cut], ref_lat[cut], atol=1e-6)
    assert np.array_equal(lon[~cut], short.read("longitudinal", idx)[~cut])
    assert np.abs(lon - ref_lon).max() < 0.01 and np.abs(lat - ref_lat).max() < 0.01
    assert np.array_equal(short.read("success", idx)[~cut], full.read("success", idx)[~cut])
    _, _, none_cut = c.full_displacements(full, idx, progress=False)
    assert not none_cut.any()


def test_relabelled_at_its_own_fraction_a_store_keeps_its_labels_and_the_criterion_is_monotone(
        stores: tuple[Path, Path]) -> None:
    full = Repository.open(stores[1])
    idx = np.arange(TRIALS)
    lon, lat = full.read("longitudinal", idx), full.read("lateral", idx)
    names = full.behaviour_names
    assert np.array_equal(c.relabel(lon, lat, names, 0.8), full.read("success", idx))
    labels = [c.relabel(lon, lat, names, f) for f in (0.5, 0.7, 0.9, 1.0)]
    for looser, stricter in zip(labels, labels[1:], strict=False):
        assert not np.any(stricter & ~looser)  # what reaches 90% of free space reaches 50% of it
    assert labels[0].sum() > labels[2].sum()  # and the fraction matters on these trials
    # The store's own robot judges its trials: its recorded description, Kurt3D's here.
    from afford.exploration.provenance import plain

    assert plain(c.store_robot(full)) == plain(RobotDescription.kurt3d())
    # Free space itself meets every criterion up to the whole of its own displacement.
    from afford._core import RobotStart, World, WorldSpec, table_5_1

    robot = World(WorldSpec(robot=RobotStart()), RobotDescription.kurt3d()).robot
    by_name = {b.name: b for b in table_5_1()}
    free = [robot.free_space_outcome(by_name[n]) for n in names]
    at_free = c.relabel([[o.longitudinal for o in free]], [[o.lateral for o in free]], names, 1.0)
    assert at_free.all()
    with pytest.raises(ValueError, match=r"displacements must be \(n, 7\) each"):
        c.relabel(lon[:, :3], lat[:, :3], names, 0.8)
    with pytest.raises(ValueError, match="success fraction must be in"):
        c.relabel(lon, lat, names, 1.5)


def test_the_experiment_learns_each_labelling_and_writes_its_results(stores: tuple[Path, Path],
                                                                       tmp_path: Path) -> None:
    """Each fraction's labels learned on the same split (ReliefF's k and the folds made small for
    40 training trials), its scores the predictions' on the held-out trials' relabelled outcomes;
    the results file, the picture and the table."""
    from afford.experiments import runner
    from afford.report.experiments import criterion_markdown, format_criterion

    out = tmp_path / "crit"
    result = runner.criterion(stores[0], out, [0.6, 0.8], n_train=40, n_test=20, kernel="linear", mirror=False,
                              cv=2, n_neighbors=3, workers=2, progress=False)
    r = json.loads((out / "results.json").read_text())
    assert r == json.loads(json.dumps(result))
    assert (out / "criterion.png").stat().st_size > 10_000
    table = format_criterion(r)
    assert "0.8 (thesis)" in table and f"{r['fractions'][0]['mean_accuracy']:.1%}" in table
    assert "| thesis (0.8) | ~94% |" in criterion_markdown(r)
    assert [f["fraction"] for f in r["fractions"]] == [0.6, 0.8] and r["train"] == 40 and r["test"] == 20
    assert r["agreement_at_store_fraction"]["simulated_to_the_end"] == 1.0
    assert 0 < r["resimulated"] < r["outcomes"] == 7 * 60
    for f in r["fractions"]:
        b = f["behaviours"]
        assert f["mean_accuracy"] == pytest.approx(np.mean([v["accuracy"] for v in b.values()]))
        assert f["mean_balanced_accuracy"] == pytest.approx(np.mean([v["balanced_accuracy"] for v in b.values()]))
        for v in b.values():
            assert round(v["accuracy"] * 20) == pytest.approx(v["accuracy"] * 20)  # k of 20 held-out trials
    # The looser criterion succeeds more often on the same held-out trials.
    assert r["fractions"][0]["mean_base_rate"] > r["fractions"][1]["mean_base_rate"]


def test_bad_fractions_and_a_store_that_cannot_say_what_was_cut_are_refused_in_one_line(
        stores: tuple[Path, Path], tmp_path: Path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    for fractions, said in (("0.5,x", "--fractions must be comma-separated numbers"),
                            ("0.5,1.2", "--fractions must each be in (0, 1]"), ("nan", "--fractions must each be")):
        code = main(["experiment", "criterion", str(stores[0]), "--out", str(tmp_path / "o"), "--fractions",
                     fractions, "--quiet"])
        err = capsys.readouterr().err
        assert code == 2 and said in err and len(err.strip().splitlines()) == 1, err
    # Checked whichever experiment runs, as every experiment's options are (docs/guide/cli.md).
    assert main(["experiment", "apertures", "complex", "--out", str(tmp_path / "o"), "--fractions", "2",
                 "--quiet"]) == 2
    assert "--fractions must each be in (0, 1]" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
    assert main(["experiment", "criterion", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "needs a source: an exploration store" in capsys.readouterr().err
    # A store explored with shortcuts before remaining_reach was recorded: which outcomes were cut
    # is unknown. (Its array taken out of the store's list of arrays: removing it from the store
    # itself is damage, which the commit log names.)
    repo = Repository.open(stores[0])
    kept = [a for a in repo.array_names() if a != "remaining_reach"]
    monkeypatch.setattr(repo, "array_names", lambda: kept)
    with pytest.raises(ValueError, match="explored with shortcuts and keeps no remaining_reach"):
        c.full_displacements(repo, np.arange(4), progress=False)
