"""The 3-D views as a person sees them: each view is written as one offline HTML file, opened from
disk by a real headless Chromium with every host unresolvable (no network), and its screenshot
checked: the scene is drawn, the objects' colours lie where the objects are (seen from above),
the highlighted points are there, and the time slider moves the robot."""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from browser import near, screenshot

import afford
from afford.cli import main
from afford.learning import AffordanceModel
from afford.pictures import viewer

#: With AFFORD_SCREENSHOTS=docs/images, the screenshots the README shows are written there.
KEEP = os.environ.get("AFFORD_SCREENSHOTS")


def keep(png: Path, name: str) -> None:
    if KEEP:
        shutil.copyfile(png, Path(KEEP) / name)


def hue(image: np.ndarray, channel: int, margin: int = 60) -> np.ndarray:
    """Pixels where one channel (0 red, 1 green, 2 blue) exceeds both others by ``margin``: that
    colour under any shading."""
    others = [c for c in range(3) if c != channel]
    return np.all(image[:, :, [channel]] > image[:, :, others] + margin, axis=2)


def dark(image: np.ndarray, level: int = 70) -> np.ndarray:
    """Near-black, grey-free pixels: the robot's body and wheels."""
    return np.all(image < level, axis=2) & (np.ptp(image, axis=2) < 20)


def centroid(mask: np.ndarray) -> np.ndarray:
    ys, xs = np.nonzero(mask)
    return np.array([xs.mean(), ys.mean()])


@contextlib.contextmanager
def no_plotly() -> Iterator[None]:
    """As if plotly were not installed."""
    import sys

    saved = {k: v for k, v in sys.modules.items() if k == "plotly" or k.startswith("plotly.")}
    for k in saved:
        del sys.modules[k]
    sys.modules["plotly"] = None  # type: ignore[assignment]
    try:
        yield
    finally:
        del sys.modules["plotly"]
        sys.modules.update(saved)


def two_objects() -> afford.World:
    """A saturated red sphere 0.6 m left and a saturated blue box 0.6 m right, 1.2 m ahead."""
    sphere = afford.sphere("ball", 0.3, 1.2, 0.6)
    sphere.color = (1.0, 0.0, 0.0)
    box = afford.box("crate", (0.3, 0.3, 0.3), 1.2, -0.6)
    box.color = (0.0, 0.0, 1.0)
    return afford.World(afford.WorldSpec(robot=afford.RobotStart(), objects=[sphere, box]))


def test_the_world_view_draws_each_object_where_it_stands(tmp_path: Path) -> None:
    html = viewer.save_html(viewer.top_view(viewer.world_figure(two_objects())), tmp_path / "world.html")
    text = html.read_text()
    assert "<script src=" not in text and "<link " not in text  # everything inside the one file
    image = screenshot(html, tmp_path / "world.png")
    # The blue box is purer blue than the robot's scanner.
    red, blue, robot = hue(image, 0), hue(image, 2, margin=100), dark(image)
    assert red.sum() > 300 and blue.sum() > 300 and robot.sum() > 300, (red.sum(), blue.sum(), robot.sum())
    # Seen from above with x up the screen: +y (the sphere) is to the left, and both are above the robot.
    r, b, o = centroid(red), centroid(blue), centroid(robot)
    assert r[0] < o[0] < b[0] and abs(r[1] - b[1]) < 5 and max(r[1], b[1]) < o[1]
    # To scale (orthographic, equal axes): sphere to box (1.2 m) is as far as the robot is from
    # their midpoint (1.2 m ahead).
    assert np.linalg.norm(r - b) == pytest.approx(np.linalg.norm(o - (r + b) / 2), rel=0.05)
    # The complex arena from the default viewpoint: every category's colour is drawn.
    arena = viewer.save_html(viewer.world_figure(afford.load_world("complex_arena")), tmp_path / "arena.html")
    picture = screenshot(arena, tmp_path / "arena.png")
    for spec in afford.load_world("complex_arena").spec().objects:
        assert near(picture, viewer._hex(spec.color), 60).sum() > 200, spec.label
    keep(tmp_path / "arena.png", "view_world.png")


def test_the_scan_view_highlights_the_grids_a_behaviour_reads(tmp_path: Path) -> None:
    world = afford.load_world("complex_arena")
    plain = viewer.save_html(viewer.scan_figure(world), tmp_path / "scan.html")
    lit = viewer.save_html(viewer.scan_figure(world, "move-forward", AffordanceModel.load("complex")),
                           tmp_path / "lit.html")
    a, b = screenshot(plain, tmp_path / "scan.png"), screenshot(lit, tmp_path / "lit.png")
    highlight_a, highlight_b = near(a, viewer.HIGHLIGHT, 30).sum(), near(b, viewer.HIGHLIGHT, 30).sum()
    assert highlight_a < 50 and highlight_b > 500, (highlight_a, highlight_b)
    keep(tmp_path / "lit.png", "view_scan.png")
    # The range image beside the cloud: black where nothing returned, greys where something did.
    right = b[:, b.shape[1] // 2:]
    greys = (np.ptp(right, axis=2) < 12) & (right.mean(axis=2) > 30) & (right.mean(axis=2) < 225)
    assert near(right, "#000000", 10).sum() > 20000 and greys.sum() > 20000, (near(right, "#000000", 10).sum(),
                                                                             greys.sum())


def test_the_trial_view_draws_each_behaviours_path_in_its_outcome(tmp_path: Path) -> None:
    from afford.exploration import EnvironmentConfig, Repository, TrialConfig, run_trials

    store = tmp_path / "store.zarr"
    run_trials(TrialConfig(EnvironmentConfig.complex()), 4, seed=3, out=store, workers=1, chunk=4, progress=False)
    success = np.asarray(Repository.open(store).array("success")[1])
    assert 0 < success.sum() < success.size  # both outcomes, so both colours must show
    fig = viewer.trial_figure(store, 1)
    names = [t.name for t in fig.data if t.type == "scatter3d" and t.name and ": " in t.name]
    assert [n.endswith("success") for n in names] == success.tolist()  # the stored outcomes, replayed
    image = screenshot(viewer.save_html(viewer.top_view(fig), tmp_path / "trial.html"), tmp_path / "trial.png")
    assert near(image, viewer.SUCCESS, 30).sum() > 100 and near(image, viewer.FAILURE, 30).sum() > 100
    keep(tmp_path / "trial.png", "view_trial.png")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run")
    assert main(["navigate", "complex", "--out", str(out), "--steps", "6", "--baseline", "--no-video", "--quiet"]) == 0
    return out


def test_the_replay_holds_what_the_physics_did(run_dir: Path) -> None:
    data = json.loads((run_dir / "replay.json").read_text())
    assert data["schema"] == "afford.replay" and [r["policy"] for r in data["runs"]] == ["networks",
                                                                                      "obstacle-avoidance"]
    results = json.loads((run_dir / "results.json").read_text())
    for run, metrics in zip(data["runs"], [results, results["baseline"]], strict=True):
        assert len(run["steps"]) == 6 == metrics["steps"]
        assert sum(s["stalled"] for s in run["steps"]) == metrics["stalls"]
        # Each step's poses run from where the last one ended, one per control step.
        for a, b in zip(run["steps"], run["steps"][1:], strict=False):
            assert np.allclose(a["robot"][-1], b["robot"][0], atol=2e-5)
        total = sum(len(s["robot"]) - 1 for s in run["steps"])
        path = np.array([r[:2] for s in run["steps"] for r in s["robot"][1:]])
        assert total == len(path) and math.isclose(
            float(np.sum(np.hypot(*np.diff(np.vstack([run["steps"][0]["robot"][0][:2], path]), axis=0).T))),
            metrics["distance_m"], rel_tol=1e-3)


def test_the_time_slider_moves_the_robot(run_dir: Path, tmp_path: Path) -> None:
    html = viewer.save_html(viewer.top_view(viewer.run_figure(run_dir)), tmp_path / "run.html")
    first = screenshot(html, tmp_path / "first.png", "#step=0", size=(1400, 800))
    last = screenshot(html, tmp_path / "last.png", "#step=100000", size=(1400, 800))
    a, b = dark(first), dark(last)
    assert a.sum() > 100 and b.sum() > 100
    # The learned policy's robot (left scene) stood elsewhere at the end than at the start.
    half = first.shape[1] // 2
    assert np.linalg.norm(centroid(a[:, :half]) - centroid(b[:, :half])) > 20
    assert (np.abs(first - last).sum(axis=2) > 60).sum() > 500  # the pictures differ where it moved
    keep(tmp_path / "last.png", "view_run.png")


def test_afford_view_writes_each_view_and_answers_bad_targets_in_one_line(run_dir: Path, tmp_path: Path,
                                                                         capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", "complex_arena", "--html", str(tmp_path / "w.html")]) == 0
    assert main(["view", "complex_arena", "--behaviour", "turn-left", "--html", str(tmp_path / "s.html")]) == 0
    assert main(["view", str(run_dir), "--html", str(tmp_path / "r.html")]) == 0
    assert all((tmp_path / f).stat().st_size > 1_000_000 for f in ("w.html", "s.html", "r.html"))
    capsys.readouterr()
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "replay.json").write_bytes(b"\xff\xfe not json")
    assert main(["view", str(bad), "--html", str(tmp_path / "x.html")]) == 2
    assert "not a replay written by afford navigate" in capsys.readouterr().err
    (bad / "replay.json").write_text(json.dumps({"schema": "something.else", "runs": []}))
    assert main(["view", str(bad), "--html", str(tmp_path / "x.html")]) == 2
    assert "expected schema 'afford.replay'" in capsys.readouterr().err
    assert main(["view", "no-such-world", "--html", str(tmp_path / "x.html")]) == 2
    assert "no world 'no-such-world'" in capsys.readouterr().err
    assert main(["view", "complex_arena", "--html", str(tmp_path)]) == 2
    assert "is a folder: expected the path of a file" in capsys.readouterr().err
    assert main(["view", str(run_dir), "--frames", "0", "--html", str(tmp_path / "x.html")]) == 2
    assert "max_frames must be at least 1, got 0" in capsys.readouterr().err
    # Without the viewer extra: one line naming it, for every view; the reproduction links no views.
    from afford.report.reproduction import write_views

    with no_plotly():
        for args in (["complex_arena"], ["complex_arena", "--behaviour", "turn-left"], [str(run_dir)]):
            assert main(["view", *args, "--html", str(tmp_path / "x.html")]) == 2
            assert "the 3-D viewer needs plotly: pip install 'afford[viewer]'" in capsys.readouterr().err
        assert write_views(tmp_path, tmp_path / "no-store.zarr") == {}


def test_one_entry_point_picks_the_view_of_what_it_is_given(run_dir: Path, tmp_path: Path) -> None:
    """afford.pictures.viewer.figure (behind show, for notebooks): a World, its scan, a store's trial or a run."""
    world = afford.load_world("complex_arena")
    assert viewer.figure(world).layout.title.text == "world"
    assert viewer.figure(world, scan=True, behaviour="turn-left").layout.title.text.startswith("scan: turn-left")
    assert viewer.figure("complex_arena").layout.title.text == "complex_arena"
    run = viewer.figure(run_dir, max_frames=3)
    # Every k-th control step, and the longer run's very last one.
    runs = json.loads((run_dir / "replay.json").read_text())["runs"]
    steps = max(sum(len(s["robot"]) for s in r["steps"]) for r in runs)
    assert len(run.frames) <= 4 and run.frames[-1].name == str(steps - 1)


def test_perform_records_every_control_step_of_what_the_physics_did() -> None:
    forward = afford.behaviour_named("move-forward")
    push = afford.World(afford.WorldSpec(robot=afford.RobotStart(), objects=[
        afford.sphere("ball", 0.3, 0.6, 0.0), afford.box("far", (0.3, 0.3, 0.3), 0.0, 2.0)]))
    plain = push.robot.perform(forward)
    assert plain.robot_poses == [] and plain.object_poses == {}  # off unless asked for
    push.reset()
    o = push.robot.perform(forward, record=True)
    assert len(o.robot_poses) == len(o.path) == forward.steps + 1
    np.testing.assert_allclose([p.position[:2] for p in o.robot_poses], np.asarray(o.path)[:, :2], atol=1e-12)
    end = push.robot.pose()
    assert np.array_equal(o.robot_poses[-1].position, end.position)
    # The pushed ball is recorded step by step and ends where the world has it; the far box never moved.
    assert list(o.object_poses) == ["ball"] and len(o.object_poses["ball"]) == forward.steps + 1
    assert np.array_equal(o.object_poses["ball"][-1].position, push.pose("ball").position)
    assert o.object_poses["ball"][-1].position[0] > 0.6 + 0.3
    # A shortcut that fast-forwards the start fills those steps from the free-space path.
    push.reset()
    fast = push.robot.perform(forward, afford.Shortcuts.all(), record=True)
    assert len(fast.robot_poses) == len(fast.path) and fast.simulated_steps < forward.steps


def test_the_robots_parts_are_its_description_placed_in_the_world() -> None:
    d = afford.RobotDescription.kurt3d()
    world = afford.World(afford.WorldSpec(robot=afford.RobotStart(1.0, 2.0, math.pi / 2)), d)
    parts = world.robot.parts()
    wheels = [p.shape for p in parts if p.part == "wheel"]
    assert len(wheels) == 2 * len(d.wheel_x) and {p.part for p in parts} == {"body", "wheel", "scanner"}
    to_robot = world.robot.pose().inverse()
    centres = sorted((round(float(c[0]), 6), round(float(c[1]), 6))
                     for c in (to_robot.apply(w.offset.position) for w in wheels))
    assert centres == sorted((round(x, 6), round(s * d.wheel_track / 2, 6)) for x in d.wheel_x for s in (-1, 1))
    assert all(w.dims[0] == pytest.approx(d.wheel_radius) and w.dims[1] == pytest.approx(d.wheel_width)
               for w in wheels)
    scanner = next(p.shape for p in parts if p.part == "scanner")
    np.testing.assert_allclose(scanner.dims, d.scanner_size)
    np.testing.assert_allclose(to_robot.apply(scanner.offset.position), (d.scanner_x, 0.0, d.scanner_z), atol=1e-9)


def test_a_trial_is_replayed_with_the_robot_that_explored_it(tmp_path: Path) -> None:
    from afford.exploration import EnvironmentConfig, TrialConfig, run_trials

    wide = afford.RobotDescription.kurt3d().scaled(1.0, 1.4, 1.0)
    run_trials(TrialConfig(EnvironmentConfig.simple()), 2, seed=1, out=tmp_path / "wide.zarr", workers=1, chunk=2,
               robot=wide, progress=False)
    robot = next(t for t in viewer.trial_figure(tmp_path / "wide.zarr", 0).data if t.name == "robot")
    assert float(np.ptp(np.asarray(robot.y))) == pytest.approx(wide.extent()[1], abs=1e-6)  # its own width


def test_a_trial_is_viewed_only_through_the_verifying_path(tmp_path: Path) -> None:
    """Chunk files swapped used to draw another trial's world labelled as trial N (rc 0); with a
    gap in the committed chunks, the error named the wrong valid range."""
    import shutil

    from afford.exploration import EnvironmentConfig, StoreDamageError, TrialConfig, run_trials
    from afford.exploration.repository import COMMIT_LOG

    store = tmp_path / "s.zarr"
    run_trials(TrialConfig(EnvironmentConfig.simple()), 8, seed=2, out=store, workers=1, chunk=4, progress=False)
    swapped = tmp_path / "swapped.zarr"
    shutil.copytree(store, swapped)
    a, b = swapped / "environments" / "c" / "0", swapped / "environments" / "c" / "1"
    a_bytes, b_bytes = a.read_bytes(), b.read_bytes()
    a.write_bytes(b_bytes)
    b.write_bytes(a_bytes)
    with pytest.raises(StoreDamageError, match="array 'environments', chunk 0 .* differs from its commit record"):
        viewer.trial_figure(swapped, 1)
    gap = tmp_path / "gap.zarr"
    shutil.copytree(store, gap)
    lines = (gap / COMMIT_LOG).read_text().splitlines(keepends=True)
    (gap / COMMIT_LOG).write_text(lines[1])  # only chunk 1 (trials 4..7) committed
    with pytest.raises(ValueError, match=r"trial 1 is not committed yet .*; 4 of its 8 trials are"):
        viewer.trial_figure(gap, 1)
    with pytest.raises(ValueError, match=r"trial 9 outside the store's trials 0..7"):
        viewer.trial_figure(gap, 9)
