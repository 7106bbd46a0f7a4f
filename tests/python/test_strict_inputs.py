"""Issue 17's reproductions 7-11, each answered in one line naming what was expected: non-UTF-8 and
absurd worlds, non-finite beam angles and ranges, images that returned nothing, malformed model
files and PCD headers, outputs that cannot be written, models used with another robot."""

from __future__ import annotations

import copy
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import afford
from afford.cli import main
from afford.learning import AffordanceModel
from afford.perception.scan_files import MIN_RETURN_SHARE, from_array


def _one_line(capsys, command: str) -> str:  # type: ignore[no-untyped-def]
    err = capsys.readouterr().err
    assert err.startswith(f"afford {command}: error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    return err


def test_world_files_must_be_utf8_and_physical(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    bad = tmp_path / "w.xml"
    bad.write_bytes(b'<world version="1">\n<object name="b\xff" shape="box" size="0.3 0.3 0.3" pos="1 0 0.15" '
                    b'density="9"/>\n</world>\n')
    with pytest.raises(afford.WorldFormatError, match=r"w.xml:2: not UTF-8: byte 0xFF"):
        afford.load_world_xml(str(bad))
    assert main(["scan", "--world", str(bad), "--png", str(tmp_path / "s.png")]) == 2
    assert "w.xml:2: not UTF-8" in _one_line(capsys, "scan")
    for attrs, message in [('radius="1e-300" density="2400"', "from 1 mm to 1 km"),
                           ('radius="0.1" density="1e308"', r"density must be in \[0.1, 1e5\]")]:
        bad.write_text(f'<world version="1">\n<object name="s" shape="sphere" pos="1 0 1" {attrs}/>\n</world>\n')
        with pytest.raises(afford.WorldFormatError, match=rf"w.xml:2: .*{message}"):
            afford.load_world_xml(str(bad))


def test_features_refuse_non_finite_angles_and_range() -> None:
    image = afford.load_world("complex_arena").robot.scan()
    ranges = np.asarray(image.ranges, dtype=np.float32)[None]
    alphas, betas = list(image.alphas), list(image.betas)
    good = np.asarray(afford.extract_features_batch(ranges, alphas, betas, 8.0))
    np.testing.assert_array_equal(good[0], np.asarray(afford.extract_features(image)))
    with pytest.raises(ValueError, match=r"alphas\[3\] = nan: beam angles must be finite radians"):
        afford.extract_features_batch(ranges, alphas[:3] + [float("nan")] + alphas[4:], betas, 8.0)
    with pytest.raises(ValueError, match=r"betas\[0\] = inf"):
        afford.extract_features_batch(ranges, alphas, [float("inf")] + betas[1:], 8.0)
    with pytest.raises(ValueError, match="max_range must be a finite positive number of metres, got nan"):
        afford.extract_features_batch(ranges, alphas, betas, float("nan"))
    with pytest.raises(ValueError, match=r"to match the 720 betas and 720 alphas, got shape \(1, 719, 720\)"):
        afford.extract_features_batch(np.ascontiguousarray(ranges[:, :719]), alphas, betas, 8.0)


def test_an_image_that_returned_almost_nothing_is_not_judged(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    # The documented share: a level Kurt3D scan sees the ground alone in 44% of its beams.
    bare = afford.World(afford.WorldSpec(robot=afford.RobotStart())).robot.scan()
    share = float(np.mean(np.isfinite(np.asarray(bare.ranges))))
    assert share == pytest.approx(0.44, abs=0.005) and share > 4 * MIN_RETURN_SHARE
    np.save(tmp_path / "all_nan.npy", np.full((720, 720), np.nan))
    assert main(["perceive", "complex", str(tmp_path / "all_nan.npy")]) == 2  # it said 5 of 7 afforded
    assert "only 0.0% of the range image's beams returned" in _one_line(capsys, "perceive")
    sparse = np.full((720, 720), np.inf)
    sparse[700:, :] = 2.0  # 2.8% of the beams
    with pytest.raises(ValueError, match=r"only 2.8% .* at least 10% must"):
        from_array(sparse).features()


def _variant(tmp_path: Path, name: str, change, sign: bool = True) -> Path:  # type: ignore[no-untyped-def]
    """The shipped model with model.json changed; signed again (json_sha256) as a model saved so
    would be, unless ``sign`` is False (an edit after saving)."""
    from afford.learning.model import meta_digest

    folder = tmp_path / name
    shutil.copytree(AffordanceModel.resolve("complex"), folder)
    meta = json.loads((folder / "model.json").read_text())
    change(meta)
    if sign:
        meta["json_sha256"] = meta_digest(meta)
    (folder / "model.json").write_text(json.dumps(meta))
    return folder


def test_malformed_model_files_are_named(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    np.save(tmp_path / "scan.npy", np.asarray(afford.load_world("complex_arena").robot.scan().ranges))
    first = next(iter(AffordanceModel.load("complex").behaviours))

    def intercept(m: dict) -> None:
        m["behaviours"][first]["intercept"] = "0.5"

    cases = [
        (_variant(tmp_path, "nobeh", lambda m: m.pop("behaviours")), "expected 'behaviours', an object"),
        (_variant(tmp_path, "icpt", intercept), f"behaviour '{first}' needs intercept as a number"),
        (_variant(tmp_path, "v1str", lambda m: m.__setitem__("schema_version", "1")),
         "schema_version is the str '1'; this afford reads the integers 1, 2, 3 and 4"),
        # A robot of [1, 2] used to skip the robot check altogether.
        (_variant(tmp_path, "robotlist", lambda m: m["info"].__setitem__("robot", [1, 2])),
         "expected 'info.robot', an object of the robot's fields the model was learned with, got list"),
    ]
    # A number edited after saving, in the right form (a calibration, the robot's track, a reported
    # accuracy), and the digest itself deleted: json_sha256 names each.
    def calibration(m: dict) -> None:
        m["behaviours"][first]["calibration"][0] *= 2

    def accuracy(m: dict) -> None:
        m["info"]["results"]["behaviours"][first]["test_accuracy"] = 0.99

    def track(m: dict) -> None:
        m["info"]["robot"]["wheel_track"] *= 0.7

    for name, change in (("calibration", calibration), ("track", track), ("accuracy", accuracy),
                         ("nodigest", lambda m: m.pop("json_sha256"))):
        cases.append((_variant(tmp_path, name, change, sign=False), "model.json is not the file that was saved"))
    deep = tmp_path / "deep"
    shutil.copytree(AffordanceModel.resolve("complex"), deep)
    (deep / "model.json").write_text("[" * 100_000 + "]" * 100_000)
    cases.append((deep, "nests deeper than any afford model does"))
    for folder, message in cases:
        assert main(["perceive", str(folder), str(tmp_path / "scan.npy")]) == 2
        assert message in _one_line(capsys, "perceive"), message


def test_the_sweeps_refuse_a_model_of_another_robot(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """experiment systematic and apertures simulate Kurt3D; a model learned for a 0.7x-wide robot
    used to be swept with it without a word (navigate refused it)."""
    def narrow(m: dict) -> None:
        m["info"]["robot"]["wheel_track"] *= 0.7

    folder = _variant(tmp_path, "narrow", narrow)
    for name in ("systematic", "apertures"):
        assert main(["experiment", name, str(folder), "--out", str(tmp_path / name), "--size", "2", "--quiet"]) == 2
        line = _one_line(capsys, "experiment")
        assert "learned with another robot or scanner" in line and "robot.wheel_track" in line, line
        assert not (tmp_path / name / "results.json").exists()


def test_pcd_headers_that_do_not_add_up_are_named(tmp_path: Path) -> None:
    from afford.perception.scan_files import read_pcd

    head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE {types}\nCOUNT {counts}\nWIDTH 2\nHEIGHT 2\nDATA ascii\n"
    body = "1 0 0\n" * 4
    for types, counts, message in [("Q Q Q", "1 1 1", "field 'x' has TYPE Q SIZE 4 COUNT 1; expected TYPE F"),
                                   ("F F F", "1 1", "3 FIELDS, 3 SIZE, 3 TYPE and 2 COUNT values")]:
        (tmp_path / "p.pcd").write_text(head.format(types=types, counts=counts) + body)
        with pytest.raises(ValueError, match=message):
            read_pcd(tmp_path / "p.pcd")


def test_outputs_are_checked_before_any_work(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    store = tmp_path / "s.zarr"
    assert main(["explore", "--env", "simple", "--trials", "4", "--chunk", "4", "--out", str(store), "--workers", "1",
                 "--quiet"]) == 0
    # learn --out EXISTING_FILE failed only after all the learning was done.
    assert main(["learn", str(store), "--out", str(blocker), "--quiet"]) == 2
    assert "is a file: expected a folder" in _one_line(capsys, "learn")
    assert main(["learn", str(store), "--out", str(tmp_path / "m"), "--quiet", "--json", str(blocker / "x")]) == 2
    assert f"{blocker} is a file, so nothing can be written under it" in _one_line(capsys, "learn")
    assert not (tmp_path / "m").exists()
    # A model is never silently overwritten.
    _variant(tmp_path, "m", lambda m: None)
    assert main(["learn", str(store), "--out", str(tmp_path / "m"), "--quiet"]) == 2
    assert "holds a model already" in _one_line(capsys, "learn")
    assert main(["explore", "--env", "simple", "--trials", "4", "--categories", "", "--out", str(tmp_path / "c.zarr"),
                 "--quiet"]) == 2
    assert "--categories is empty: give a value" in _one_line(capsys, "explore")
    assert main(["explore", "--env", "simple", "--trials", "4", "--categories", " , ", "--out",
                 str(tmp_path / "c.zarr"), "--quiet"]) == 2
    assert "--categories must name at least one category" in _one_line(capsys, "explore")


def test_a_model_knows_its_robot_and_refuses_another(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    model = AffordanceModel.load("complex")
    kurt = afford.RobotDescription.kurt3d()
    assert model.robot_differences(kurt) == [] and model.scanner_differences(afford.ScannerConfig()) == []
    narrow = kurt.scaled(1.0, 0.7, 1.0)
    differ = model.robot_differences(narrow)
    assert differ and "wheel_track" in differ
    # A body-scaling model (learned for 0.7x Kurt3D) on the standard robot: refused, naming what differs.
    info = copy.deepcopy(model.info)
    from afford.exploration.provenance import plain

    info["robot"] = plain(narrow)
    other = AffordanceModel(model.behaviours, model.layout, info)
    with pytest.raises(ValueError, match=r"another robot or scanner .*robot.wheel_track.* pass --any-robot"):
        other.check_robot(kurt, afford.ScannerConfig())
    assert "robot.wheel_track" in other.check_robot(kurt, afford.ScannerConfig(), allow=True)
    folder = tmp_path / "narrow"
    other.save(folder)
    assert main(["navigate", str(folder), "--out", str(tmp_path / "nav"), "--steps", "1", "--no-video",
                 "--quiet"]) == 2
    assert "robot.wheel_track" in _one_line(capsys, "navigate")
    cfg = afford.ScannerConfig()
    cfg.max_range = 4.0
    assert model.scanner_differences(cfg) == ["max_range"]


@pytest.mark.parametrize("command", [["scan", "--png", "{blocked}/s.png"],
                                     ["demo", "--only-behaviours", "--picture", "{blocked}/p.png"],
                                     ["navigate", "complex", "--out", "{blocked}/nav", "--steps", "1"]])
def test_an_output_under_a_file_is_one_line(command: list[str], tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    assert main([part.format(blocked=blocker) for part in command]) == 2
    assert f"{blocker} is a file, so nothing can be written under it" in _one_line(capsys, command[0])


def test_an_unreachable_scheduler_is_one_line(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    dask = pytest.importorskip("dask")
    pytest.importorskip("distributed")
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        assert main(["explore", "--trials", "2", "--out", str(tmp_path / "s.zarr"), "--scheduler",
                     "tcp://127.0.0.1:9", "--quiet"]) == 2
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in _one_line(capsys, "explore")
