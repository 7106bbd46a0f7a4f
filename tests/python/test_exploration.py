"""Exploration: environments against Table 6.1's geometry, trials against the core run by hand,
the repository's commits, splits and errors, resume after SIGKILL, and the Dask path."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import afford
from afford.cli import main
from afford.exploration import (
    CATEGORIES,
    EnvironmentConfig,
    EnvironmentSpec,
    Repository,
    TrialConfig,
    generate,
    run_trial,
    run_trials,
)
from afford.exploration.repository import COMMIT_LOG
from afford.exploration.runner import CRASH_HOOK

LENGTH, WIDTH, _ = afford.RobotDescription.kurt3d().extent()


def beyond_footprint(x: float, y: float) -> tuple[float, float]:
    """(distance beyond the footprint along the ray from the centre, bearing in degrees)."""
    a = math.atan2(y, x)
    c, s = abs(math.cos(a)), abs(math.sin(a))
    edge = min(LENGTH / 2 / c if c > 1e-12 else math.inf, WIDTH / 2 / s if s > 1e-12 else math.inf)
    return math.hypot(x, y) - edge, math.degrees(a)


def test_simple_environment_is_one_object_40_cm_ahead() -> None:
    for seed in range(20):
        env = generate(EnvironmentConfig.simple(), seed)
        assert len(env.objects) == 1
        obj = env.objects[0]
        assert obj.pose.position[0] == pytest.approx(LENGTH / 2 + 0.4, abs=1e-12)
        assert obj.pose.position[1] == pytest.approx(0.0, abs=1e-12)
        assert obj.label in CATEGORIES
        dims = [d for d in obj.shapes[0].dims if d > 0]
        size = [2 * dims[0]] + dims[1:] if obj.label != "box" else dims
        assert all(0.2 - 1e-12 <= d <= 0.4 + 1e-12 for d in size)


def test_complex_environment_follows_table_6_1_and_touches_nothing() -> None:
    config = EnvironmentConfig.complex()
    seen = set()
    for seed in range(8):
        env = generate(config, seed)
        assert len(env.objects) == 10
        for o in env.objects:
            d, bearing = beyond_footprint(o.pose.position[0], o.pose.position[1])
            assert 0.2 - 1e-9 <= d <= 1.7 + 1e-9 and -90 - 1e-9 <= bearing <= 90 + 1e-9
            seen.add(o.label)
        afford.World(env.world_spec())  # the core's own overlap check accepts the whole layout
    assert seen == set(CATEGORIES)


def test_room_environment_is_a_cluttered_room_seen_from_a_free_random_pose() -> None:
    """The room set-up: cluttered_room of a seed at ROOM_SEED_BASE and up (no evaluation's), moved
    rigidly into the start frame of a robot standing free anywhere in it, facing anywhere."""
    from afford.execution.evaluation import EVALUATION_SEEDS, TUNING_SEEDS
    from afford.exploration.environments import ROOM_SEED_BASE, cluttered_room

    assert ROOM_SEED_BASE > max(*EVALUATION_SEEDS, *TUNING_SEEDS) and ROOM_SEED_BASE >= 2**31  # random_seeds < 2^31
    config = EnvironmentConfig.room()
    headings = []
    for seed in range(12):
        env = generate(config, seed)
        assert len(env.objects) == 44 and sum(o.fixed for o in env.objects) == 4
        walls = {o.name: np.asarray(o.pose.position) for o in env.objects if o.label == "wall"}
        # A rigid motion keeps the walls 8.1 m and 5.1 m apart (centre to centre: the room plus a
        # wall's thickness), and the robot (the origin) between each pair.
        east_west, north_south = walls["wall-east"] - walls["wall-west"], walls["wall-north"] - walls["wall-south"]
        assert np.linalg.norm(east_west[:2]) == pytest.approx(8.1)
        assert np.linalg.norm(north_south[:2]) == pytest.approx(5.1)
        for a, b in ((walls["wall-west"], east_west), (walls["wall-south"], north_south)):
            t = float(np.dot(-a[:2], b[:2]) / np.dot(b[:2], b[:2]))
            assert 0.0 < t < 1.0
        assert all(o.pose.position[2] > 0 for o in env.objects)  # heights untouched
        headings.append(math.atan2(east_west[1], east_west[0]))  # the room's x axis in the robot's frame
        afford.World(env.world_spec())  # the core's overlap check: the robot touches nothing
    assert np.ptp(np.unwrap(np.sort(headings))) > math.radians(180)  # facing every way, not along the room
    # The room is cluttered_room's: the same objects, sizes and mutual distances as the room itself.
    import random

    room = cluttered_room(ROOM_SEED_BASE + random.Random(0).randrange(2**31))
    env = generate(config, 0)
    assert [o.name for o in room.objects] == [o.name for o in env.objects]
    p = [np.asarray(o.pose.position) for o in room.objects]
    q = [np.asarray(o.pose.position) for o in env.objects]
    assert np.linalg.norm(p[10] - p[20]) == pytest.approx(np.linalg.norm(q[10] - q[20]))
    assert generate(config, 5).to_xml() == generate(config, 5).to_xml() != generate(config, 6).to_xml()


def test_room_trials_record_their_config_and_older_configs_keep_their_provenance() -> None:
    room = TrialConfig.named("room")
    assert room.behaviours == TrialConfig.named("complex").behaviours
    assert TrialConfig.from_json(room.to_json()) == room
    assert tuple(room.to_json()["environment"]["room_size"]) == (8.0, 5.0)
    # room_size is left out of the other set-ups' JSON: stores explored before it existed resume.
    assert "room_size" not in TrialConfig.named("complex").to_json()["environment"]
    with pytest.raises(ValueError, match="room_size must be a length and a width of finite metres > 2"):
        EnvironmentConfig(name="room", room_size=(1.0, 5.0))
    r = run_trial(0, 11, room)
    assert len(r.success) == 7 and "wall" in r.categories


def test_environments_are_functions_of_their_seed() -> None:
    config = EnvironmentConfig.complex()
    a, b, c = generate(config, 3).to_xml(), generate(config, 3).to_xml(), generate(config, 4).to_xml()
    assert a == b and a != c
    back = EnvironmentSpec.from_xml(a, 3)
    assert back.to_xml() == a


def test_categories_can_be_restricted_and_bad_configs_are_named() -> None:
    env = generate(EnvironmentConfig.complex(categories=("sphere", "box")), 1)
    assert {o.label for o in env.objects} <= {"sphere", "box"}
    with pytest.raises(ValueError, match="unknown categories"):
        EnvironmentConfig.complex(categories=("pyramid",))
    with pytest.raises(ValueError, match="size must be a range"):
        EnvironmentConfig(size=(0.4, 0.2))
    with pytest.raises(ValueError, match="expected 'simple', 'complex' or 'room'"):
        EnvironmentConfig.named("cluttered")
    with pytest.raises(RuntimeError, match="found no free place"):
        generate(EnvironmentConfig(n_objects=40, distance=(0.2, 0.3), max_attempts=50), 0)


def test_a_trial_is_the_core_run_by_hand() -> None:
    config = TrialConfig(environment=EnvironmentConfig.complex())
    r = run_trial(5, 11, config)
    again = run_trial(5, 11, config)
    np.testing.assert_array_equal(r.features, again.features)
    np.testing.assert_array_equal(r.longitudinal, again.longitudinal)
    # By hand, from the stored world: the same scan noise seed, the same behaviours and shortcuts.
    world = afford.World(afford.parse_world_xml(r.environment_xml, "<trial>"))
    scanner = afford.ScannerConfig()
    scanner.seed = r.seed
    np.testing.assert_array_equal(afford.extract_features(world.robot.scan(scanner)), r.features)
    for k, b in enumerate(afford.BEHAVIOURS):
        o = world.robot.perform(b, afford.Shortcuts.all())
        world.reset()
        assert o.success == r.success[k] and np.float32(o.longitudinal) == r.longitudinal[k]


def test_repository_round_trip_commits_and_splits(tmp_path: Path) -> None:
    config = TrialConfig(environment=EnvironmentConfig.simple(), save_range_images=True)
    summary = run_trials(config, 10, seed=2, out=tmp_path / "s.zarr", workers=2, chunk=4, progress=False)
    assert summary.trials == 10 and summary.ran == 10
    repo = Repository.open(tmp_path / "s.zarr")
    np.testing.assert_array_equal(repo.committed(), np.arange(10))
    X, y = repo.dataset("move-forward")
    assert X.shape == (10, 35100) and X.dtype == np.float32 and y.dtype == bool
    r7 = run_trial(7, 2, config)
    np.testing.assert_array_equal(X[7], r7.features)
    assert y[7] == r7.success[3]
    np.testing.assert_array_equal(repo.array("range_images")[7], r7.range_image)
    assert repo.array("environments")[7] == r7.environment_xml
    train, test = repo.split(6, 4, seed=0)
    assert len(train) == 6 and len(test) == 4 and not set(train) & set(test)
    with pytest.raises(ValueError, match="cannot split 10 committed trials"):
        repo.split(8, 4)
    with pytest.raises(KeyError, match="no behaviour 'fly'"):
        repo.dataset("fly")
    attrs = repo.attrs
    assert attrs["afford_version"] == afford.__version__ and attrs["feature_layout"]["size"] == 35100
    assert attrs["robot"]["wheel_radius"] == afford.RobotDescription.kurt3d().wheel_radius
    # A torn last line of the commit log is no commit; a committed chunk is never rewritten.
    log = (tmp_path / "s.zarr" / COMMIT_LOG).read_text().splitlines(keepends=True)
    (tmp_path / "s.zarr" / COMMIT_LOG).write_text("".join(line for line in log if '"chunk":2,' not in line)
                                                  + next(line for line in log if '"chunk":2,' in line)[:-1])
    assert 2 not in Repository.open(tmp_path / "s.zarr").committed_chunks()
    writable = Repository.open(tmp_path / "s.zarr", mode="r+")
    with pytest.raises(ValueError, match="committed already"):
        writable.write_chunk(0, [run_trial(i, 2, config) for i in range(4)])


def test_a_store_of_another_run_is_refused(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "s.zarr"
    assert main(["explore", "--env", "simple", "--trials", "4", "--chunk", "2", "--out", str(out), "--workers", "1",
                 "--quiet"]) == 0
    assert main(["explore", "--env", "complex", "--trials", "4", "--chunk", "2", "--out", str(out), "--quiet"]) == 2
    # Another environment, and the simple one tries move-forward alone: both are named.
    assert "another configuration (trial_config, behaviours differ)" in capsys.readouterr().err
    assert main(["explore", "--env", "simple", "--trials", "4", "--chunk", "2", "--out", str(out), "--seed", "9",
                 "--quiet"]) == 2
    assert "run_seed" in capsys.readouterr().err
    junk = tmp_path / "junk"
    junk.mkdir()
    assert main(["explore", "--trials", "4", "--out", str(junk), "--quiet"]) == 2
    assert "not an exploration store" in capsys.readouterr().err
    assert main(["explore", "--trials", "0", "--out", str(tmp_path / "x.zarr")]) == 2
    assert main(["explore", "--trials", "2", "--categories", "pyramid", "--out", str(tmp_path / "y.zarr")]) == 2
    assert "unknown categories" in capsys.readouterr().err
    with pytest.raises(ValueError, match="not an afford exploration store"):
        import zarr

        zarr.open_group(str(tmp_path / "other.zarr"), mode="w")
        (tmp_path / "other.zarr" / COMMIT_LOG).touch()
        Repository.open(tmp_path / "other.zarr")


def _explore_cmd(out: Path, trials: int = 24) -> list[str]:
    return [sys.executable, "-m", "afford.cli", "explore", "--env", "simple", "--trials", str(trials), "--chunk", "4",
            "--seed", "5", "--workers", "2", "--out", str(out), "--quiet"]


def _arrays(path: Path) -> dict[str, np.ndarray]:
    repo = Repository.open(path)
    names = ["features", "success", "longitudinal", "lateral", "heading_change", "touched", "simulated_steps", "seeds",
             "environments", "categories"]
    return {n: np.asarray(repo.array(n)[:]) for n in names}


@pytest.mark.parametrize("moment", ["features", "commit"])
def test_sigkill_mid_write_then_resume_equals_an_uninterrupted_run(tmp_path: Path, report: list[str],
                                                                   moment: str) -> None:
    whole = tmp_path / "whole.zarr"
    subprocess.run(_explore_cmd(whole), check=True, timeout=300)
    # Killed (the whole process group, workers too) in the middle of writing chunk 3: after its
    # features, before its outcomes and its commit; or half-way through its commit line.
    crashed = tmp_path / "crashed.zarr"
    env = dict(os.environ, **{CRASH_HOOK: f"3:{moment}"})
    proc = subprocess.run(_explore_cmd(crashed), env=env, timeout=300, start_new_session=True, capture_output=True,
                          text=True)
    # The afford command outlives the run it supervises (afford.cli.supervise) and names its death.
    assert proc.returncode == 128 + signal.SIGKILL, proc.stderr
    assert proc.stderr.endswith("afford explore: error: the run was killed (SIGKILL: kill -9, or the kernel's "
                                "out-of-memory killer)\n"), proc.stderr
    repo = Repository.open(crashed)
    committed = repo.committed_chunks()
    assert 3 not in committed and len(committed) >= 1  # readable, with every committed chunk
    # verify names what the kill left: a torn commit line when it struck the commit, else nothing.
    found = repo.verify()
    assert found.sound and found.torn == (moment == "commit") and found.committed == len(committed)
    X, _ = repo.dataset("move-forward")
    assert np.isfinite(X).all()
    before = len(committed)
    subprocess.run(_explore_cmd(crashed), check=True, timeout=300)
    a, b = _arrays(whole), _arrays(crashed)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert Repository.open(crashed).verify().sound
    report.append(f"kill and resume: SIGKILL while writing chunk 3's {moment} left {before} of 6 chunks committed and "
                  "readable; the resumed store equals the uninterrupted one array for array")


def test_sigkill_at_any_moment_leaves_a_readable_store(tmp_path: Path) -> None:
    out = tmp_path / "killed.zarr"
    proc = subprocess.Popen(_explore_cmd(out, trials=48), start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline:  # wait for a commit or two, then kill whatever is happening
        log = out / COMMIT_LOG
        if log.exists() and log.read_text().count("\n") >= 2:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    repo = Repository.open(out)
    idx = repo.committed()
    assert len(idx) >= 8
    X, y = repo.dataset("move-forward")
    assert np.isfinite(X).all() and len(y) == len(idx)
    subprocess.run(_explore_cmd(out, trials=48), check=True, timeout=300)
    assert len(Repository.open(out)) == 48


def test_dask_local_cluster_gives_the_same_trials(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    config = TrialConfig(environment=EnvironmentConfig.simple())
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with cluster, distributed.Client(cluster) as client:
        summary = run_trials(config, 8, seed=3, out=tmp_path / "dask.zarr", executor=client.get_executor(), chunk=4,
                             progress=False)
    assert summary.trials == 8
    local = run_trials(config, 8, seed=3, out=tmp_path / "local.zarr", workers=2, chunk=4, progress=False)
    assert local.trials == 8
    a, b = _arrays(tmp_path / "dask.zarr"), _arrays(tmp_path / "local.zarr")
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_explore_command_json_summary(tmp_path: Path) -> None:
    out_json = tmp_path / "summary.json"
    assert main(["explore", "--env", "simple", "--trials", "8", "--chunk", "4", "--out", str(tmp_path / "s.zarr"),
                 "--workers", "2", "--quiet", "--json", str(out_json)]) == 0
    s = json.loads(out_json.read_text())
    # The thesis's simple environment tries move-forward alone (section 6.1).
    assert s["trials"] == 8 and set(s["success_rate"]) == {"move-forward"}
    assert sum(row["trials"] for row in s["by_category"].values()) == 8


def test_trials_of_a_few_behaviours_record_what_the_full_trial_does(tmp_path: Path) -> None:
    store = tmp_path / "two.zarr"
    assert main(["explore", "--env", "complex", "--trials", "4", "--chunk", "4", "--out", str(store), "--workers", "1",
                 "--quiet", "--behaviours", "turn-right,move-forward"]) == 0
    repo = Repository.open(store)
    assert repo.behaviour_names == ["turn-right", "move-forward"]
    X, ys = repo.datasets()
    assert list(ys) == ["turn-right", "move-forward"]
    # Each behaviour starts from the same reset world, so its outcome is the full trial's.
    full = [run_trial(i, 0, TrialConfig(EnvironmentConfig.complex())) for i in range(4)]
    names = [b.name for b in afford.BEHAVIOURS]
    for k, name in enumerate(["turn-right", "move-forward"]):
        np.testing.assert_array_equal(ys[name], [r.success[names.index(name)] for r in full])
        np.testing.assert_array_equal(repo.array("longitudinal")[:, k],
                                      [r.longitudinal[names.index(name)] for r in full])
    np.testing.assert_array_equal(X, np.stack([r.features for r in full]))
    with pytest.raises(ValueError, match="distinct names of Table 5.1"):
        TrialConfig(behaviours=("move-forward", "fly"))
    with pytest.raises(ValueError, match="distinct names of Table 5.1"):
        TrialConfig(behaviours=("move-forward", "move-forward"))
    with pytest.raises(KeyError, match="the store holds turn-right, move-forward"):
        repo.dataset("turn-left")


def test_a_custom_robot_reaches_the_worker_processes_whole(tmp_path: Path) -> None:
    import pickle

    from afford.exploration.provenance import plain

    # Every field changed, so a field the pickle forgot would come back as Kurt3D's.
    robot = afford.RobotDescription.kurt3d().scaled(1.1, 0.8, 0.9)
    robot.name, robot.wheel_friction, robot.scanner_max_pitch = "narrow", 0.93, 1.2
    back = pickle.loads(pickle.dumps(robot))
    assert plain(back) == plain(robot) and plain(back) != plain(afford.RobotDescription.kurt3d())
    store = tmp_path / "narrow.zarr"
    run_trials(TrialConfig(EnvironmentConfig.simple()), 4, seed=2, out=store, workers=2, chunk=4, robot=robot,
               progress=False)
    here = run_trial(3, 2, TrialConfig(EnvironmentConfig.simple()), robot)  # in this process
    repo = Repository.open(store)
    assert repo.attrs["robot"]["name"] == "narrow"
    assert np.array_equal(repo.features()[3], here.features)


def test_one_field_table_serves_bindings_pickling_and_provenance() -> None:
    import pickle

    from afford._core import RoundedPrism
    from afford.exploration.provenance import plain, robot_from_plain

    for cls in (afford.RobotDescription, RoundedPrism):
        data = {n for n in dir(cls()) if not n.startswith("_") and n != "FIELDS" and not callable(getattr(cls(), n))}
        assert set(cls.FIELDS) == data, f"{cls.__name__}: fields bound outside its table"
    # Every field set to a value of its own, so one the pickle or the provenance forgot comes back
    # as it was in a default-made description.
    robot = afford.RobotDescription()
    k = 0.0
    for name in afford.RobotDescription.FIELDS:
        k += 1.0
        value = getattr(robot, name)
        if isinstance(value, str):
            setattr(robot, name, f"robot-{k}")
        elif isinstance(value, RoundedPrism):
            for part in RoundedPrism.FIELDS:
                k += 1.0
                setattr(value, part, k)
            setattr(robot, name, value)
        elif isinstance(value, list):
            setattr(robot, name, [k, k + 0.5])
        elif isinstance(value, np.ndarray):
            setattr(robot, name, (k, k + 0.25, k + 0.5))
        else:
            setattr(robot, name, k)
    back = pickle.loads(pickle.dumps(robot))
    fields = plain(robot)
    assert list(fields) == list(afford.RobotDescription.FIELDS) and fields["bulk"]["mass"] > fields["base"]["mass"] > 0
    assert plain(back) == fields
    assert plain(robot_from_plain(fields)) == fields


def test_trial_seeds_are_the_cores_splitmix64_as_before() -> None:
    """trial_seed uses the core's mixer (afford._core.mix64); every stored trial's seed is what the
    earlier pure-Python splitmix64 gave, here the oracle."""
    from afford._core import mix64
    from afford.exploration import trial_seed

    def oracle(run_seed: int, index: int) -> int:
        z = (run_seed * 0x9E3779B97F4A7C15 + index + 1) & 0xFFFFFFFFFFFFFFFF
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
        return (z ^ (z >> 31)) >> 1

    for run_seed in (0, 1, 5, 2026, 2**40 + 3, -7):
        for index in (0, 1, 2, 999, 9_999_999):
            assert trial_seed(run_seed, index) == oracle(run_seed, index), (run_seed, index)
    assert mix64(0) == 0xE220A8397B1DCDAF  # splitmix64's first output from state 0


def test_each_set_up_tries_what_the_thesis_tried_there() -> None:
    """Section 6.1: the simple environment tries move-forward alone, the complex one all seven;
    TrialConfig.named is the one home of that, and an explicit list wins."""
    simple, complex_ = TrialConfig.named("simple"), TrialConfig.named("complex")
    assert simple.behaviours == ("move-forward",) and simple.environment == EnvironmentConfig.simple()
    assert complex_.behaviours == tuple(b.name for b in afford.BEHAVIOURS)
    assert complex_.environment == EnvironmentConfig.complex()
    chosen = TrialConfig.named("simple", behaviours=("turn-left",), categories=("box",), shortcuts=False)
    assert chosen.behaviours == ("turn-left",) and not chosen.shortcuts
    assert chosen.environment == EnvironmentConfig.named("simple", ("box",))


def test_a_recorded_robot_is_rebuilt_from_its_fields() -> None:
    """robot_from_plain gives back the RobotDescription a store or model recorded (every field,
    nested prisms included), and None for fields that make none."""
    from afford.exploration.provenance import plain, robot_from_plain

    robot = afford.RobotDescription.kurt3d().scaled(1.1, 0.7, 0.9)
    robot.name, robot.wheel_friction = "narrow", 0.93
    back = robot_from_plain(plain(robot))
    assert back is not None and plain(back) == plain(robot) != plain(afford.RobotDescription.kurt3d())
    assert robot_from_plain({"wheel_radius": "wide"}) is None and robot_from_plain({"no_such_field": 1}) is None
    assert robot_from_plain(None) is None


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _descendants(pid: int) -> list[int]:
    """The processes ``pid`` started, and theirs (the afford command's supervised run, its workers)."""
    out, todo = [], [pid]
    while todo:
        found = _children(todo.pop())
        out += found
        todo += found
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_a_store_has_one_writer_and_a_second_is_refused_naming_the_first(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from afford.exploration.repository import WRITER_LOCK, writer_lock

    out = tmp_path / "one.zarr"
    args = ["explore", "--env", "simple", "--trials", "8", "--chunk", "4", "--workers", "1", "--quiet", "--out",
            str(out)]
    assert main(args[:4] + ["4"] + args[5:]) == 0  # 4 trials made
    with writer_lock(out):  # another writer, here: explore must not touch the store
        before = (out / COMMIT_LOG).read_bytes()
        assert main(args) == 2
        err = capsys.readouterr().err
        assert f"is being written by process {os.getpid()}" in err and len(err.strip().splitlines()) == 1
        assert (out / COMMIT_LOG).read_bytes() == before
    assert main(args) == 0 and len(Repository.open(out)) == 8  # the lock released, the run goes on
    assert (out / WRITER_LOCK).read_text().strip() == str(os.getpid())  # the last writer's id
    # A writer in another process holds it for the whole run: a second explore is refused meanwhile.
    proc = subprocess.Popen(_explore_cmd(tmp_path / "busy.zarr", trials=48), stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 120
        while not (tmp_path / "busy.zarr" / COMMIT_LOG).exists() and time.time() < deadline:
            time.sleep(0.05)
        writer = _children(proc.pid)  # the afford command's supervised run (afford.cli.supervise) writes
        second = subprocess.run(_explore_cmd(tmp_path / "busy.zarr", trials=48), capture_output=True, text=True,
                                timeout=120)
    finally:
        proc.wait(timeout=300)
    assert len(writer) == 1, writer
    assert second.returncode == 2 and f"is being written by process {writer[0]}" in second.stderr
    assert proc.returncode == 0 and Repository.open(tmp_path / "busy.zarr").verify().sound


def test_workers_are_bounded_before_any_work(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from afford.exploration.runner import MAX_WORKERS_PER_CORE, default_workers

    limit = MAX_WORKERS_PER_CORE * default_workers()
    for command in (["explore", "--trials", "3", "--out", str(tmp_path / "w.zarr"), "--workers", str(limit + 1)],
                    ["explore", "--trials", "3", "--out", str(tmp_path / "w.zarr"), "--workers", "0"],
                    ["learn", str(tmp_path / "none.zarr"), "--out", str(tmp_path / "m"), "--jobs", "100000"]):
        assert main(command) == 2, command
        err = capsys.readouterr().err
        assert f"must be an integer 1 .. {limit}" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "w.zarr").exists()
    with pytest.raises(ValueError, match=f"workers must be an integer 1 .. {limit}"):
        run_trials(TrialConfig(EnvironmentConfig.simple()), 3, workers=10**5)


@pytest.mark.parametrize("how", ["SIGKILL", "SIGTERM"])
def test_a_killed_explore_leaves_no_worker_and_sigterm_is_answered_like_ctrl_c(tmp_path: Path, how: str) -> None:
    proc = subprocess.Popen(_explore_cmd(tmp_path / "k.zarr", trials=400), stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    # The supervised run and the pool's two workers (and its helpers).
    while len(_descendants(proc.pid)) < 3 and time.time() < deadline:
        time.sleep(0.05)
    while not (tmp_path / "k.zarr" / COMMIT_LOG).exists() and time.time() < deadline:
        time.sleep(0.05)
    workers = _descendants(proc.pid)
    assert len(workers) >= 3, workers
    assert workers
    proc.send_signal(getattr(signal, how))
    _, err = proc.communicate(timeout=120)
    if how == "SIGTERM":
        assert proc.returncode == 130 and err.strip() == ("afford explore: interrupted; rerun the same command to "
                                                          "resume"), err
    else:
        assert proc.returncode == -signal.SIGKILL
    deadline = time.time() + 20
    while any(_alive(w) for w in workers) and time.time() < deadline:
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers), "workers outlived their parent"


def test_a_dask_scheduler_that_dies_mid_run_is_one_line_and_the_store_resumes(tmp_path: Path) -> None:
    """A killed Dask scheduler ended `afford explore --scheduler` in CancelledError's traceback
    (and Dask's own logged ones); it is one line now, and the store it leaves resumes locally to
    the trials of an uninterrupted run."""
    pytest.importorskip("distributed")
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--port", str(port),
                                  "--no-dashboard"], **quiet)
    worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                               "--nworkers", "1", "--no-dashboard"], **quiet)
    store = tmp_path / "dask.zarr"
    try:
        run = subprocess.Popen([sys.executable, "-m", "afford.cli", "explore", "--env", "simple", "--trials", "120",
                                "--out", str(store), "--scheduler", address, "--chunk", "4", "--quiet"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 120
        log = store / COMMIT_LOG
        while time.monotonic() < deadline and not (log.exists() and len(log.read_text().splitlines()) >= 3):
            time.sleep(0.2)
        scheduler.kill()
        _, err = run.communicate(timeout=180)
    finally:
        for p in (scheduler, worker):
            p.kill()
            p.wait()
    assert run.returncode == 2, err
    assert err.strip().splitlines() == [err.strip()] and "Traceback" not in err, err
    assert f"the Dask cluster at {address} cancelled the trials" in err and "rerun the same command to resume" in err
    committed = len((store / COMMIT_LOG).read_text().splitlines())
    assert 3 <= committed < 30
    summary = run_trials(TrialConfig.named("simple"), 120, seed=0, out=store, workers=2, chunk=4, progress=False)
    assert summary.trials == 120
    run_trials(TrialConfig.named("simple"), 40, seed=0, out=tmp_path / "local.zarr", workers=2, chunk=4, progress=False)
    a, b = _arrays(store), _arrays(tmp_path / "local.zarr")
    for name in b:
        np.testing.assert_array_equal(a[name][:40], b[name], err_msg=name)
