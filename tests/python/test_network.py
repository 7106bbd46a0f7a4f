"""The grid network (afford.learning.network) and its bench (afford bench network): numpy's answers
are torch's, the answers are their own mirror image, training learns a local rule of the grids,
saved files round-trip and foreign or broken ones are refused by name."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from afford._core import FeatureLayout
from afford.learning.network import (
    BAND,
    GridNetwork,
    NetworkConfig,
    _as_network,
    _module,
    band_columns,
    band_mirror,
    ensemble_proba,
    train_network,
)

torch = pytest.importorskip("torch")  # the test extra installs it; this names the missing dependency

NAMES = ["turn-sharp-left", "turn-left", "turn-smooth-left", "move-forward", "turn-smooth-right", "turn-right",
         "turn-sharp-right"]
TWINS = [6, 5, 4, 3, 2, 1, 0]
ROOT = Path(__file__).resolve().parents[2]


def random_network(width: int = 4, hidden: int = 8, seed: int = 0) -> GridNetwork:
    """A network of random weights (torch's initialisation), channels standardised by 0.5 +- 0.3."""
    torch.manual_seed(seed)
    config = NetworkConfig(width=width, hidden=hidden)
    net = _module(torch, config, len(NAMES))
    shell = GridNetwork(NAMES, TWINS, np.full(39, 0.5, np.float32), np.full(39, 0.3, np.float32), [], BAND, config)
    return _as_network(net, shell)


def band_features(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).random((n, band_columns().size), dtype=np.float32)


def test_the_band_is_grid_rows_15_to_29_and_mirroring_keeps_a_grid_in_its_row() -> None:
    layout = FeatureLayout()
    cols = band_columns(layout)
    assert cols[0] == layout.grid_slice(15 * 30).start and cols[-1] == layout.grid_slice(30 * 30 - 1).stop - 1
    assert cols.size == 15 * 30 * 39
    P = band_mirror(layout)
    assert sorted(P.tolist()) == list(range(cols.size)) and (P[P] == np.arange(cols.size)).all()  # an involution
    full = np.asarray(layout.mirror_permutation())
    assert (full[cols] - cols[0] == P).all()
    # The first band grid (row 15, column 0) becomes row 15's last column.
    assert P[0] // 39 == 29 and P[39 * 29] // 39 == 0


def test_numpys_answers_are_torchs() -> None:
    torch.manual_seed(3)
    config = NetworkConfig(width=5, hidden=7)
    module = _module(torch, config, len(NAMES)).eval()
    mean, std = np.linspace(0.1, 1.0, 39, dtype=np.float32), np.linspace(0.2, 2.0, 39, dtype=np.float32)
    net = _as_network(module, GridNetwork(NAMES, TWINS, mean, std, [], BAND, config))
    X = band_features(9, seed=1)
    T = net.tensor(X)
    with torch.no_grad():
        expected = module(torch.from_numpy(T)).numpy()
    np.testing.assert_allclose(net.logits(T), expected, rtol=1e-4, atol=1e-5)
    # The standardised tensor: band column k of grid (r, c) channel f is T[:, f, r, c].
    layout = FeatureLayout()
    g = 17 * 30 + 4  # grid row 17, column 4: band row 2
    k = layout.grid_slice(g).start + 2 - band_columns(layout)[0]
    assert T[3, 2, 2, 4] == pytest.approx((X[3, k] - mean[2]) / std[2], rel=1e-6)


def test_the_answers_are_their_own_mirror_image() -> None:
    net = random_network()
    X = band_features(6)
    p = net.predict_proba(X)
    assert p.shape == (6, 7) and ((p > 0) & (p < 1)).all()
    np.testing.assert_allclose(net.predict_proba(X[:, band_mirror()])[:, TWINS], p, atol=1e-6)
    # Full feature vectors are read through the band.
    full = np.zeros((6, len(FeatureLayout())), np.float32)
    full[:, band_columns()] = X
    np.testing.assert_allclose(net.predict_proba(full), p, atol=1e-7)


def test_bad_features_are_refused_by_name() -> None:
    net = random_network()
    X = band_features(3)
    X[1, 40] = np.nan
    with pytest.raises(ValueError, match=r"NaN or infinite values \(row 1, band column 40\)"):
        net.predict_proba(X)
    with pytest.raises(ValueError, match=r"features of shape \(n, 35100\) or its band's \(n, 17550\), got \(3, 100\)"):
        net.tensor(np.zeros((3, 100)))


def test_a_saved_network_round_trips_and_foreign_or_broken_files_are_refused(tmp_path: Path) -> None:
    net = random_network(seed=2)
    path = net.save(tmp_path / "net.npz")
    back = GridNetwork.load(path)
    X = band_features(4)
    np.testing.assert_array_equal(back.predict_proba(X), net.predict_proba(X))
    assert back.behaviours == NAMES and back.twins == TWINS and back.config == net.config
    with pytest.raises(ValueError, match=r"model\.npz: not a grid network saved by afford"):
        GridNetwork.load(ROOT / "python" / "afford" / "models" / "complex" / "model.npz")
    torn = tmp_path / "torn.npz"
    torn.write_bytes(path.read_bytes()[:2000])
    with pytest.raises(ValueError, match=r"torn\.npz: not a grid network saved by afford"):
        GridNetwork.load(torn)
    flipped = bytearray(path.read_bytes())
    flipped[len(flipped) // 2] ^= 0xFF  # inside a layer's data: the zip's CRC refuses it
    (tmp_path / "flipped.npz").write_bytes(bytes(flipped))
    with pytest.raises(ValueError, match=r"flipped\.npz"):
        GridNetwork.load(tmp_path / "flipped.npz")
    header = {"format": "something-else", "version": 1}
    arrays = {f"layer{k}": a for k, a in enumerate(net.layers)}
    np.savez(tmp_path / "other.npz", header=np.frombuffer(json.dumps(header).encode(), np.uint8), mean=net.mean,
             std=net.std, **arrays)
    with pytest.raises(ValueError, match=r"format 'something-else', expected 'afford-grid-network'"):
        GridNetwork.load(tmp_path / "other.npz")
    wrong = GridNetwork(NAMES, TWINS, net.mean, net.std, [*net.layers[:3], net.layers[3][:2], *net.layers[4:]])
    with pytest.raises(ValueError, match=r"layer3 has shape \(2,\), expected \(4,\)"):
        GridNetwork.load(wrong.save(tmp_path / "wrong.npz"))


def test_a_networks_outcome_is_kept_and_networks_of_the_wrong_one_are_refused_by_file(tmp_path: Path) -> None:
    from afford.execution.network_policy import load_clean_networks, load_networks

    success, clean = random_network(seed=2), random_network(seed=3)
    clean.info["outcome"] = "clean"
    assert success.outcome == "success"  # a network saved before outcomes were recorded learned success
    success.save(tmp_path / "network-0.npz")
    assert load_clean_networks(tmp_path) == []  # no clean/: P(clean) from the model's SVMs
    (tmp_path / "clean").mkdir()
    clean.save(tmp_path / "clean" / "network-0.npz")
    [back] = load_clean_networks(tmp_path)
    assert back.outcome == "clean" and load_networks(tmp_path)[0].outcome == "success"
    np.testing.assert_array_equal(back.predict_proba(band_features(3)), clean.predict_proba(band_features(3)))
    clean.save(tmp_path / "network-1.npz")  # a clean network among those of success
    with pytest.raises(ValueError, match=r"network-1\.npz: a network of the clean outcome where those of success"):
        load_networks(tmp_path)
    success.save(tmp_path / "clean" / "network-1.npz")
    with pytest.raises(ValueError, match=r"clean/network-1\.npz: a network of the success outcome where those of "
                                         r"clean"):
        load_clean_networks(tmp_path)
    with pytest.raises(ValueError, match="the same outcome, got clean and success"):
        ensemble_proba([success, clean], band_features(2))
    odd = random_network(seed=4)
    odd.info["outcome"] = "speed"
    with pytest.raises(ValueError, match=r"odd\.npz: a network of the outcome 'speed'"):
        GridNetwork.load(odd.save(tmp_path / "odd.npz"))


def _blocks() -> list[list[int]]:
    """The band columns of the mean range of grid rows 20-22 in four blocks of grid columns: those
    of sharp-left, left, smooth-left and (the middle ones) move-forward."""
    layout = FeatureLayout()
    start = band_columns(layout)[0]
    return [[layout.grid_slice(r * 30 + c).start + 2 - start for r in (20, 21, 22) for c in cols]
            for cols in (range(0, 4), range(5, 9), range(9, 13), range(13, 17))]


def local_rule(X: np.ndarray) -> np.ndarray:
    """Successes from the band's mean ranges in blocks of grids: each turn reads its own block of
    columns (grid rows 20-22), its twin the mirrored block, move-forward the middle columns."""
    P = band_mirror()
    Y = np.zeros((len(X), 7), bool)
    for k, idx in enumerate(_blocks()):
        Y[:, k] = X[:, idx].mean(axis=1) > 0.5
        Y[:, TWINS[k]] = X[:, P[idx]].mean(axis=1) > 0.5  # the twin's outcome: the rule on the mirror image
    return Y


def scenes(n: int, seed: int) -> np.ndarray:
    """Band features that vary only where local_rule reads (one uniform value in [0, 1) over each
    block), and barely elsewhere."""
    rng = np.random.default_rng(seed)
    X = (0.5 + 0.02 * rng.standard_normal((n, band_columns().size))).astype(np.float32)
    for idx in _blocks():  # each block (and its mirror image) one value a scene, as an obstacle's range
        for cols in (idx, band_mirror()[idx]):
            X[:, cols] = rng.random((n, 1), dtype=np.float32)
    return X


def test_training_learns_a_local_rule_of_the_grids_and_keeps_the_best_epoch() -> None:
    X, Xt = scenes(400, seed=4), scenes(300, seed=5)
    Y, Yt = local_rule(X), local_rule(Xt)
    np.testing.assert_array_equal(local_rule(X[:, band_mirror()]), Y[:, TWINS])  # the rule is mirror-consistent
    seen: list[tuple[int, float]] = []
    config = NetworkConfig(width=4, hidden=16, epochs=6, batch=40, lr=5e-3, dropout=0.0)
    net = train_network(X, Y, NAMES, TWINS, config, seed=0, progress=lambda e, a: seen.append((e, a)))
    accuracy = ((net.predict_proba(Xt) > 0.5) == Yt).mean(axis=0)
    majority = np.maximum(Yt.mean(axis=0), 1 - Yt.mean(axis=0))
    assert (accuracy >= 0.8).all() and (accuracy > majority + 0.2).all(), (accuracy, majority)
    curve = net.info["validation_curve"]
    assert [e for e, _ in seen] == list(range(6)) and [a for _, a in seen] == curve
    assert net.info["best_epoch"] == int(np.argmax(curve)) and net.info["validation_trials"] == 40
    # The same seed trains the same network.
    once = NetworkConfig(width=4, hidden=16, epochs=1, batch=40)
    a, b = (train_network(X[:100], Y[:100], NAMES, TWINS, once, seed=1) for _ in range(2))
    np.testing.assert_array_equal(a.predict_proba(Xt[:20]), b.predict_proba(Xt[:20]))
    # An ensemble is the mean of its networks.
    other = random_network(width=4, hidden=16)
    np.testing.assert_allclose(ensemble_proba([net, other], Xt[:5]),
                               0.5 * (net.predict_proba(Xt[:5]) + other.predict_proba(Xt[:5])), atol=1e-12)


def test_training_examples_are_the_trials_then_their_mirror_images_gathered_per_batch() -> None:
    """The training set is never materialised: its channel statistics (chunked, in float64) are
    numpy's over the trials and their mirror images concatenated, and a batch mixing both halves
    is those rows of that concatenation as grid tensors."""
    from afford.learning.network import BAND, _channel_stats, _examples

    X = scenes(50, seed=9)
    X[:, ::7] *= 3.0  # channels of other scales than the scenes' [0, 1)
    fit = np.array([1, 4, 5, 9, 13, 20, 31, 40, 47])
    whole = np.concatenate([X[fit], X[fit][:, band_mirror()]])
    T = whole.reshape(-1, BAND[1] - BAND[0], 30, whole.shape[1] // ((BAND[1] - BAND[0]) * 30)).astype(np.float64)
    mean, std = _channel_stats(X, fit, band_mirror(), chunk=4)  # several chunks, the last one short
    np.testing.assert_allclose(mean, T.mean(axis=(0, 1, 2)), rtol=1e-6)
    np.testing.assert_allclose(std, T.std(axis=(0, 1, 2)) + 1e-6, rtol=1e-5)
    shell = GridNetwork(NAMES, TWINS, mean, std, [], BAND, NetworkConfig())
    batch = np.array([0, 12, 3, 9, 17, 8])  # fit trials and mirror images (>= len(fit)), mixed
    np.testing.assert_array_equal(_examples(shell, X, fit, band_mirror(), batch).numpy(), shell.tensor(whole[batch]))


def test_training_refuses_what_it_cannot_learn_from(monkeypatch: pytest.MonkeyPatch) -> None:
    X = band_features(40)
    Y = local_rule(X)
    Y[:, 3] = True
    with pytest.raises(ValueError, match="move-forward: every training trial succeeded"):
        train_network(X, Y, NAMES, TWINS, NetworkConfig(epochs=1))
    bad = X.copy()
    bad[7, 11] = np.inf
    with pytest.raises(ValueError, match=r"trial 7, band column 11"):
        train_network(bad, local_rule(X), NAMES, TWINS)
    with pytest.raises(ValueError, match="twins must pair the 7 behaviours"):
        train_network(X, local_rule(X), NAMES, [6, 5, 4, 3, 2, 0, 1])
    with pytest.raises(ValueError, match=r"successes must be \(trials, behaviours\) = \(40, 7\)"):
        train_network(X, local_rule(X)[:, :3], NAMES, TWINS)
    with pytest.raises(ValueError, match="network epochs must be a positive int"):
        NetworkConfig(epochs=0)
    monkeypatch.setitem(sys.modules, "torch", None)
    with pytest.raises(ImportError, match=r"pip install 'afford\[network\]'"):
        train_network(X, local_rule(X), NAMES, TWINS)


def test_the_bench_trains_on_the_models_trials_and_scores_beside_it(
        complex_store: Callable[[str, int, int], Path], tmp_path: Path) -> None:
    from afford.bench import network as bench
    from afford.exploration import Repository
    from afford.learning import AffordanceModel
    from afford.learning import network_runner as runner
    from afford.learning.runner import learn_repository

    store = complex_store("curve", 80, 45)  # the curve tests' store
    repo = Repository.open(store)
    model, learned = learn_repository(repo, n_train=60, n_test=20, kernel="linear", clean=False, n_jobs=1,
                                      compare=False, noise_trials=0, n_neighbors=3, cv=3, curve=())
    model.save(tmp_path / "model")
    r = runner.learn_networks(store, tmp_path / "model", seeds=(0, 1),
                              config=NetworkConfig(width=4, hidden=8, epochs=2), out=tmp_path / "nets")
    assert r["n_train"] == 60 and r["n_test"] == 20 and r["kernel"] == "linear"
    # The run's own cost: its wall time holds the reads and every training; its peak memory is the process's.
    assert r["wall_s"] >= r["read_s"] + sum(s["seconds"] for s in r["per_seed"])
    from afford.resources import own_peak_mb
    assert 0 < r["peak_rss_mb"] <= own_peak_mb()
    for name, b in learned["behaviours"].items():
        assert r["svm"]["test_accuracy"][name] == b["test_accuracy"]  # the model's own held-out figure
    assert r["ensembles"][0]["test_accuracy"] == r["per_seed"][0]["test_accuracy"]
    assert r["standard_error"] == pytest.approx(np.sqrt(r["svm"]["mean"] * (1 - r["svm"]["mean"]) / 20))
    nets = [GridNetwork.load(tmp_path / "nets" / f"network-{s}.npz") for s in (0, 1)]
    Xt, yt = repo.datasets(list(model.behaviours), np.asarray(model.info["test"]))
    p_svm = np.stack([model.afforded_proba(Xt)[n] for n in model.behaviours], 1)
    p = 0.5 * (ensemble_proba(nets, Xt) + p_svm)
    for k, name in enumerate(model.behaviours):
        assert r["ensembles"][1]["with_svm"][name] == pytest.approx(float(np.mean((p[:, k] > 0.5) == yt[name])))
    assert bench.earns_place(r) == (r["ensembles"][1]["test_accuracy"]["mean"] - r["svm"]["mean"]
                                    > r["standard_error"])
    assert "2 networks and the SVM" in bench.markdown([r], ["x.json"])
    # The band is read in the store's order, a few trials at a time, and put back in the order asked.
    shuffled = np.random.default_rng(3).permutation(80)
    from afford.learning.network import band_columns
    band = band_columns()
    assert np.array_equal(runner._band_features(repo, shuffled, band, batch=7),
                          repo.read("features", shuffled)[:, band])
    # Repository.read holds one run of chunks at a time and gives the rows in the order asked for.
    assert np.array_equal(repo.read("features", shuffled[:30]), repo.read("features")[shuffled[:30]])
    other = complex_store("relieff-sampling", 40, 43)  # the relieff-sampling tests' store: another run
    with pytest.raises(ValueError, match="is not the run"):
        runner.learn_networks(other, tmp_path / "model", seeds=(0,), config=NetworkConfig(epochs=1))
    assert AffordanceModel.load(tmp_path / "model").info["train"] == model.info["train"]


def test_the_bench_learns_the_clean_outcome_beside_the_models_clean_svms(
        complex_store: Callable[[str, int, int], Path], tmp_path: Path) -> None:
    from afford.exploration import Repository
    from afford.learning import network_runner as runner
    from afford.learning.runner import learn_repository

    store = complex_store("curve", 80, 45)
    repo = Repository.open(store)
    model, learned = learn_repository(repo, n_train=60, n_test=20, kernel="linear", clean=True, n_jobs=1,
                                      compare=False, noise_trials=0, n_neighbors=3, cv=3, curve=())
    model.save(tmp_path / "model")
    r = runner.learn_networks(store, tmp_path / "model", seeds=(0,), config=NetworkConfig(width=4, hidden=8, epochs=2),
                              out=tmp_path / "nets" / "clean", outcome="clean")
    assert r["outcome"] == "clean"
    for name, b in learned["clean"]["behaviours"].items():
        assert r["svm"]["test_accuracy"][name] == b["test_accuracy"]  # the clean SVMs' own held-out figure
    [net] = [GridNetwork.load(tmp_path / "nets" / "clean" / "network-0.npz")]
    assert net.outcome == "clean"
    test = np.asarray(model.info["test"])
    Xt, _ = repo.datasets(list(model.behaviours), test)
    clean_t = ~repo.read("blocking_contact", test)[:, [repo.behaviour_index(n) for n in net.behaviours]]
    p = net.predict_proba(Xt)
    for k, name in enumerate(net.behaviours):  # scored against staying clean, not against success
        scored = float(np.mean((p[:, k] > 0.5) == clean_t[:, k]))
        assert r["per_seed"][0]["test_accuracy"][name] == pytest.approx(scored)
    with pytest.raises(ValueError, match="compared with a model's clean models"):
        runner.learn_networks(store, curve=(tmp_path / "c.json", 60), outcome="clean")
    with pytest.raises(ValueError, match="outcome must be one of success, clean"):
        runner.learn_networks(store, tmp_path / "model", outcome="speed")


def test_the_network_policy_scans_the_band_once_a_step_and_answers_what_a_full_scan_would() -> None:
    import afford
    from afford._core import RobotStart, World, WorldSpec, extract_features
    from afford.execution.network_policy import NetworkPolicy, load_networks
    from afford.learning import AffordanceModel

    model = AffordanceModel.load("complex")  # its clean models answer P(clean)
    nets = [random_network(seed=5), random_network(seed=6)]
    world = World(WorldSpec(robot=RobotStart(), objects=[afford.box("b", (0.2, 0.3, 0.2), 0.7, 0.1)]))
    policy = NetworkPolicy(nets, model, online=False)
    ranked = list(afford.BEHAVIOURS)
    d = policy.choose(world.robot, ranked, seed=3)
    asked = [n for n in ranked if n.name in d.probabilities]
    assert len(asked) >= 2  # the rule weighed several behaviours ...
    rows = [g // 30 for g in policy.grids]
    assert d.rows == (max(rows) + 1 - min(rows)) * 24 and d.grids == len(policy.grids)  # ... from one scan
    assert set(range(450, 900)) <= set(policy.grids) and d.rows < d.full_rows
    cfg = afford.ScannerConfig()
    cfg.seed = 3
    full = np.asarray(extract_features(world.robot.scan(cfg), FeatureLayout()))[None]
    expected = ensemble_proba(nets, full)[0]
    for b in asked:
        k = NAMES.index(b.name)
        assert d.probabilities[b.name] == pytest.approx(expected[k], abs=1e-6)
        clean = model.clean[b.name].predict_proba(full)[0, 1]
        assert d.clean[b.name] == pytest.approx(clean, abs=1e-9)
    # Online, a contact with what stays put corrects the clean model; a failure teaches the networks nothing.
    from afford.execution.policies import Preferences

    online = NetworkPolicy(nets, model, preferences=Preferences(min_success=0.0, failure_cost=0.0))
    d = online.choose(world.robot, ranked, seed=3)
    assert d.behaviour is not None
    before = model.clean[d.behaviour].predict_proba(full)[0, 1]
    assert online.learn(d.behaviour, succeeded=False, clean=True) is False
    assert online.learn(d.behaviour, succeeded=True, clean=False) is True and online.updates == 1
    assert online.clean[d.behaviour].predict_proba(full)[0, 1] < before  # corrected on its own copy
    assert model.clean[d.behaviour].predict_proba(full)[0, 1] == before  # the caller's model as it was
    with pytest.raises(ValueError, match="no network-\\*.npz"):
        load_networks(ROOT / "worlds")
    with pytest.raises(ValueError, match="same behaviours"):
        NetworkPolicy([nets[0], GridNetwork(NAMES[::-1], TWINS, nets[0].mean, nets[0].std, nets[0].layers)], model)


def test_clean_networks_answer_p_clean_from_the_band_alone_and_the_svms_are_not_asked() -> None:
    import afford
    from afford._core import RobotStart, World, WorldSpec, extract_features
    from afford.execution.network_policy import NetworkPolicy
    from afford.learning import AffordanceModel
    from afford.learning.network import band_columns

    model = AffordanceModel.load("complex")
    nets, cleans = [random_network(seed=5)], [random_network(seed=7), random_network(seed=8)]
    for c in cleans:
        c.info["outcome"] = "clean"
    world = World(WorldSpec(robot=RobotStart(), objects=[afford.box("b", (0.2, 0.3, 0.2), 0.7, 0.1)]))
    policy = NetworkPolicy(nets, model, online=False, clean_networks=cleans)
    assert policy.grids == list(range(450, 900))  # the band's grids only: no clean SVM's grid is scanned
    ranked = list(afford.BEHAVIOURS)
    d = policy.choose(world.robot, ranked, seed=3)
    assert d.features == band_columns().size
    cfg = afford.ScannerConfig()
    cfg.seed = 3
    full = np.asarray(extract_features(world.robot.scan(cfg), FeatureLayout()))[None]
    expected = ensemble_proba(cleans, full)[0]
    assert d.clean and all(d.clean[b] == pytest.approx(expected[NAMES.index(b)], abs=1e-6) for b in d.clean)
    assert any(abs(d.clean[b] - model.clean[b].predict_proba(full)[0, 1]) > 1e-3 for b in d.clean)
    online = NetworkPolicy(nets, model, clean_networks=cleans)
    d = online.choose(world.robot, ranked, seed=3)
    if d.behaviour is not None:  # networks do not learn online: a contact corrects nothing
        assert online.learn(d.behaviour, succeeded=True, clean=False) is False and online.updates == 0
    with pytest.raises(ValueError, match="networks learn success, and its clean networks the clean outcome"):
        NetworkPolicy(cleans, model)
    with pytest.raises(ValueError, match="networks learn success, and its clean networks the clean outcome"):
        NetworkPolicy(nets, model, clean_networks=nets)


def test_the_cli_names_what_the_bench_needs_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from afford.cli import main

    assert main(["bench", "network", "--store", "x"]) == 2
    assert main(["bench", "network", "--store", "x", "--curve", "c.json"]) == 2  # a curve's size needs --train
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["afford bench: error: afford bench network needs --store and either --model (a learned SVM "
                   "model of that store) or --curve RESULTS with --train N (a learning curve's size)"] * 2
    assert main(["bench", "network", "--store", "x", "--model", "complex", "--seeds", "0,0"]) == 2
    assert capsys.readouterr().err.strip() == "afford bench: error: --seeds must name distinct seeds, got '0,0'"
    (tmp_path / "empty").mkdir()
    assert main(["evaluate", "complex", "--networks", str(tmp_path / "empty"), "--rooms", "1", "--steps", "1",
                 "--out", str(tmp_path / "ev")]) == 2
    assert "no network-*.npz" in capsys.readouterr().err
    assert main(["bench", "network", "--store", "x", "--curve", "/dev/zero", "--train", "8000"]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "afford bench: error: --curve /dev/zero is a device: expected a results file (JSON) afford wrote"]


@pytest.mark.parametrize("obj, afforded", [
    ("sphere", True), ("lying", True), ("box", False), ("cylinder", False), (None, True),
])
def test_the_shipped_networks_perceive_what_the_physics_does(obj: str | None, afforded: bool) -> None:
    """The network shipped beside `complex` (afford bench network on 48,000 trials of the learning
    curve's store) on the scenes the shipped model's test asks: a sphere and a lying cylinder roll
    away, a box and an upright cylinder 75 cm ahead do not, the open floor is free; the physics
    agrees."""
    import afford
    from afford._core import RobotStart, World, WorldSpec, extract_features
    from afford.execution.network_policy import load_networks

    made = {"sphere": lambda: afford.sphere("s", 0.25, 0.65, 0.0),
            "lying": lambda: afford.lying_cylinder("l", 0.25, 0.35, 0.7, 0.0),
            "box": lambda: afford.box("b", (0.3, 0.3, 0.3), 0.75, 0.0),
            "cylinder": lambda: afford.cylinder("c", 0.35, 0.35, 0.7, 0.0)}
    world = World(WorldSpec(robot=RobotStart(), objects=[made[obj]()] if obj else []))
    nets = load_networks("complex")
    assert len(nets) == 1 and nets[0].info["trials"] == 48_000
    features = np.asarray(extract_features(world.robot.scan(afford.ScannerConfig()), FeatureLayout()))[None]
    p = ensemble_proba(nets, features)[0, nets[0].behaviours.index("move-forward")]
    assert bool(p > 0.5) is afforded, p
    assert world.robot.perform(afford.behaviour_named("move-forward")).success is afforded


def test_the_committed_48k_network_is_scored_on_the_curves_split_and_clears_the_issues_bar() -> None:
    """bench/results/network-48k.json: its SVM figures are the learning curve's at 48,000 trials of
    the same store (the split the bench took from it), and the network's held-out accuracy is what
    the learning page says: its mean and move-forward above the thesis's figure, two behaviours
    under it, move-forward at least the higher target and every behaviour the lower
    (afford.bench.curve.TARGETS)."""
    from afford import thesis
    from afford.bench.curve import TARGETS

    r = json.loads((ROOT / "bench" / "results" / "network-48k.json").read_text())
    curve = json.loads((ROOT / "bench" / "results" / "curve.json").read_text())
    size = next(s for s in curve["sizes"] if s["n_train"] == r["n_train"] == 48_000)
    assert r["svm"]["from"] == "bench/results/curve.json" and r["store_run_seed"] == curve["store_run_seed"]
    assert r["svm"]["test_accuracy"] == size["accuracy"]["rbf"] and r["n_test"] == curve["n_test"]
    acc = r["ensembles"][-1]["test_accuracy"]
    behaviours = {n: acc[n] for n in r["behaviours"]}
    assert acc["mean"] == pytest.approx(np.mean(list(behaviours.values())))
    assert acc["mean"] > thesis.ACCURACY and behaviours["move-forward"] > thesis.ACCURACY
    assert sum(a < thesis.ACCURACY for a in behaviours.values()) == 2
    assert behaviours["move-forward"] >= max(TARGETS) and min(behaviours.values()) >= min(TARGETS)


def test_the_committed_clean_network_is_the_one_its_results_describe_and_beats_the_clean_svms() -> None:
    """docs/results/networks-clean-48k-s7050: the network of the clean outcome in clean/, beside a
    copy of the shipped network of success (what `afford evaluate --networks` reads), is the one
    bench/results/network-clean-48k.json scored; the learning page says it beats the clean SVMs of
    the same 48,000 trials by more than the test set's standard error."""
    from afford.bench.network import earns_place
    from afford.execution.network_policy import load_clean_networks, load_networks

    folder = ROOT / "docs" / "results" / "networks-clean-48k-s7050"
    r = json.loads((ROOT / "bench" / "results" / "network-clean-48k.json").read_text())
    [clean] = load_clean_networks(folder)
    [success] = load_networks(folder)
    assert clean.outcome == "clean" and r["outcome"] == "clean" and clean.info["trials"] == r["n_train"] == 48_000
    assert clean.info["seconds"] == r["per_seed"][0]["seconds"] and clean.info["store"] == r["store"]
    shipped = GridNetwork.load(ROOT / "python" / "afford" / "models" / "complex" / "networks" / "network-0.npz")
    assert all(np.array_equal(a, b) for a, b in zip(success.layers, shipped.layers, strict=True))
    assert earns_place(r) and r["ensembles"][0]["test_accuracy"]["mean"] - r["svm"]["mean"] > r["standard_error"]
    assert not (ROOT / "python" / "afford" / "models" / "complex" / "networks" / "clean").exists()  # not shipped


def test_the_committed_3k_runs_clear_the_issues_small_store_bar_where_the_learning_page_says() -> None:
    """bench/results/network-2k-s7250.json and -s7350.json: 2,000 / 1,000 splits of two 3,000-trial
    stores that nothing was settled on. What the learning page says of them: every ensemble of two or
    more networks clears SMALL_STORE_BAR on both, one network alone of the eight misses it (seed 0 on
    seed 7350's store, by one behaviour), the SVM misses it on both, and on the store the networks
    were settled on (network-2k.json) the ensembles miss it by turn-smooth-left alone."""
    from afford.bench.network import SMALL_STORE_BAR, clears_small_store_bar, lowest

    runs = {seed: json.loads((ROOT / "bench" / "results" / f"network-2k-s{seed}.json").read_text())
            for seed in (7250, 7350)}
    missed = []
    for seed, r in runs.items():
        assert r["store_run_seed"] == seed and (r["n_train"], r["n_test"]) == (2000, 1000)
        assert r["store"] == f"data/complex-3k-s{seed}.zarr" and r["seeds"] == [0, 1, 2, 3]
        for e in r["ensembles"][1:]:
            assert clears_small_store_bar(e["test_accuracy"], r), (seed, e["networks"])
        missed += [(seed, s["seed"]) for s in r["per_seed"] if not clears_small_store_bar(s["test_accuracy"], r)]
        assert not clears_small_store_bar({**r["svm"]["test_accuracy"], "mean": r["svm"]["mean"]}, r)
    assert missed == [(7350, 0)]
    [one] = [s["test_accuracy"] for s in runs[7350]["per_seed"] if s["seed"] == 0]
    assert sum(one[n] < SMALL_STORE_BAR["every"] for n in runs[7350]["behaviours"]) == 1
    settled = json.loads((ROOT / "bench" / "results" / "network-2k.json").read_text())
    for e in settled["ensembles"][1:]:
        acc = e["test_accuracy"]
        assert [n for n in settled["behaviours"] if acc[n] < SMALL_STORE_BAR["every"]] == ["turn-smooth-left"]
        assert acc["mean"] >= SMALL_STORE_BAR["mean"] and lowest(acc, settled) == acc["turn-smooth-left"]


def test_afford_learn_networks_puts_them_in_the_model_that_navigation_then_perceives_through(
        complex_store: Callable[[str, int, int], Path], tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    """afford learn --networks: one network per seed on the model's own training trials, in its
    networks/ (load_networks of the model finds them), scored beside the SVMs on its test trials in
    networks/results.json, the report and --json; a model replaced without --networks loses the old
    model's networks (learned on other trials); bad seeds and a missing PyTorch are refused in one
    line before anything is learned."""
    from afford.cli import main
    from afford.execution.network_policy import load_networks, model_networks
    from afford.learning import AffordanceModel

    store = complex_store("curve", 80, 45)
    out = tmp_path / "m"
    base = ["learn", str(store), "--out", str(out), "--train", "60", "--test", "20", "--kernel", "linear",
            "--no-clean", "--no-compare", "--noise-trials", "0", "--curve", "none", "--jobs", "1", "--quiet"]
    assert main([*base, "--networks", "0,3", "--network-epochs", "2", "--json", str(tmp_path / "r.json")]) == 0
    said = capsys.readouterr().out
    assert "2 network(s): mean" in said and "networks written to" in said
    model = AffordanceModel.load(out / "model")
    nets = load_networks(out / "model")
    assert [n.info["trials"] for n in nets] == [60, 60] and model_networks(out / "model") == out / "model" / "networks"
    assert sorted(p.name for p in (out / "model" / "networks").glob("network-*.npz")) == ["network-0.npz",
                                                                                          "network-3.npz"]
    r = json.loads((out / "model" / "networks" / "results.json").read_text())
    assert r["n_train"] == 60 and r["n_test"] == 20 and r["seeds"] == [0, 3]
    for name, b in model.info["results"]["behaviours"].items():
        assert r["svm"]["test_accuracy"][name] == b["test_accuracy"]  # scored beside the model's own figure
    assert json.loads((tmp_path / "r.json").read_text())["networks"]["per_seed"] == r["per_seed"]
    assert "## Grid networks on the same trials" in (out / "report.md").read_text()
    # Replaced without --networks: the old networks go with the model they were learned beside.
    assert main([*base, "--overwrite", "--seed", "1"]) == 0
    assert "removed the replaced model's 2 network(s)" in capsys.readouterr().out
    assert model_networks(out / "model") is None and not (out / "model" / "networks" / "results.json").exists()
    # Refused in one line, before the SVMs are learned.
    for bad, message in ((["--networks", "0,0"], "--networks must name at most 64 distinct seeds, got '0,0'"),
                         (["--networks", "x"], "--networks must be comma-separated integers or ranges"),
                         (["--networks", "0", "--network-epochs", "0"], "--network-epochs must be 1 .. 10,000")):
        assert main([*base, "--out", str(tmp_path / "bad"), *bad]) == 2
        assert message in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()

    def no_torch() -> None:
        raise ImportError("training a grid network needs PyTorch: pip install 'afford[network]'")

    monkeypatch.setattr("afford.learning.network.require_torch", no_torch)
    assert main([*base, "--out", str(tmp_path / "bad"), "--networks", "0"]) == 2
    assert capsys.readouterr().err.strip() == ("afford learn: error: --networks: training a grid network needs "
                                               "PyTorch: pip install 'afford[network]'")
    assert not (tmp_path / "bad").exists()


def test_issue_26s_other_goals_stand_in_their_committed_results() -> None:
    """What the stop note calls met, each from its committed results: 8,000 / 2,000 of both
    10,000-trial stores, the networks' mean and move-forward >= 92%; the shipped network decides
    every behaviour from one scan in <= 2 ms; the kernel's learning at 8,000 trials <= 2x the linear
    pipeline's in the same run; 48,000 trials learned in <= 20 min and <= 8 GB; afford reproduce,
    with the kernel learner, in <= 5 min."""
    from afford.bench.curve import kernel_time_ratio
    from afford.bench.network import best_ensemble

    results = ROOT / "bench" / "results"
    for name in ("network-8k", "network-8k-s7150"):
        r = json.loads((results / f"{name}.json").read_text())
        acc = best_ensemble(r)["test_accuracy"]
        assert r["n_train"] == 8000 and r["n_test"] == 2000
        assert acc["mean"] >= 0.92 and acc["move-forward"] >= 0.92, name
    shipped = json.loads((results / "network-48k.json").read_text())
    assert shipped["decide_ms_per_scan"] <= 2.0
    curve = json.loads((results / "curve.json").read_text())
    assert kernel_time_ratio(next(s for s in curve["sizes"] if s["n_train"] == 8000)) <= 2.0
    run = json.loads((ROOT / "docs" / "results" / "learn-50k-s7050.json").read_text())["run"]
    assert run["seconds"] <= 20 * 60 and run["peak_rss_mb"] <= 8 * 1024
    assert (run["goals"]["seconds"], run["goals"]["peak_rss_mb"]) == (1200.0, 8192.0)
    repro = json.loads((ROOT / "docs" / "reproduction" / "results.json").read_text())
    assert repro["seconds"]["total"] <= 5 * 60 and repro["learning"]["kernel"] == "rbf"
