"""Range images from files: a simulated scan written as .npy, .png (mm) and .pcd reads back with
its ranges and geometry, gives the features the core computes, and the model's answers; foreign
and malformed files are refused, naming what was expected."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import afford
from afford.cli import main
from afford.scan_files import from_array, from_range_image, read_pcd, read_png_mm, read_scan, write_scan


@pytest.fixture(scope="module")
def image() -> afford.RangeImage:
    return afford.load_world("complex_arena").robot.scan()


def test_array_round_trip_gives_the_cores_features(image: afford.RangeImage, tmp_path: Path) -> None:
    scan = from_range_image(image)
    back = read_scan(write_scan(tmp_path / "s.npy", scan))
    assert np.array_equal(back.ranges, np.asarray(image.ranges))
    assert np.allclose(back.alphas, image.alphas, atol=1e-12) and np.allclose(back.betas, image.betas, atol=1e-12)
    assert np.array_equal(back.features(), np.asarray(afford.extract_features(image)))


def test_png_in_millimetres_and_pcd_keep_the_ranges(image: afford.RangeImage, tmp_path: Path) -> None:
    scan = from_range_image(image)
    r = np.asarray(image.ranges)
    ok = np.isfinite(r)
    png = read_png_mm(write_scan(tmp_path / "s.png", scan))
    assert np.array_equal(np.isfinite(png.ranges), ok)
    assert np.max(np.abs(png.ranges[ok] - r[ok])) <= 0.0005 + 1e-6  # rounded to the millimetre
    pcd = read_pcd(write_scan(tmp_path / "s.pcd", scan))
    assert np.array_equal(np.isfinite(pcd.ranges), ok)
    assert np.allclose(pcd.ranges[ok], r[ok], rtol=1e-6, atol=1e-6)


def test_no_returns_and_bad_arrays() -> None:
    a = np.full((720, 720), 2.0)
    a[0, 0], a[0, 1], a[0, 2], a[0, 3] = np.nan, 0.0, -1.0, -np.inf  # none of these is a return
    scan = from_array(a)
    assert np.isposinf(scan.ranges[0, :4]).all() and scan.ranges[0, 4] == 2.0
    with pytest.raises(ValueError, match="2-D array of real metres"):
        from_array(np.zeros((2, 720, 720)))
    with pytest.raises(ValueError, match="720 x 720 range image"):
        from_array(np.ones((100, 100))).features()


def test_foreign_files_are_refused(image: afford.RangeImage, tmp_path: Path) -> None:
    import cv2

    cv2.imwrite(str(tmp_path / "eight.png"), np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError, match="16-bit PNG of millimetres"):
        read_png_mm(tmp_path / "eight.png")
    (tmp_path / "flat.pcd").write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\n"
                                       "HEIGHT 1\nPOINTS 3\nDATA ascii\n0 0 0\n1 1 1\n2 2 2\n")
    with pytest.raises(ValueError, match="unorganised point cloud"):
        read_pcd(tmp_path / "flat.pcd")
    # The same points with the rows upside down: they no longer lie along their beams.
    scan = from_range_image(image)
    scan.ranges = np.ascontiguousarray(scan.ranges[::-1])
    path = write_scan(tmp_path / "flipped.pcd", scan)
    data = path.read_bytes()
    head, body = data.split(b"DATA binary\n")
    xyz = np.frombuffer(body, np.float32).reshape(720, 720, 3)[::-1]
    path.write_bytes(head + b"DATA binary\n" + np.ascontiguousarray(xyz).tobytes())
    with pytest.raises(ValueError, match="off its beam"):
        read_pcd(path)
    truncated = tmp_path / "short.pcd"
    truncated.write_bytes(head + b"DATA binary\n" + body[:1000])
    with pytest.raises(ValueError, match="binary body holds 1000 bytes"):
        read_pcd(truncated)
    with pytest.raises(ValueError, match=".npy array of metres"):
        read_scan(tmp_path / "scan.txt")


def test_perceive_command_answers_like_the_model(image: afford.RangeImage, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from afford.learning import AffordanceModel

    path = write_scan(tmp_path / "s.npy", from_range_image(image))
    assert main(["perceive", "complex", str(path), "--json", str(tmp_path / "a.json")]) == 0
    answers = json.loads((tmp_path / "a.json").read_text())["afforded"]
    assert answers == AffordanceModel.load("complex").predict_image(image)
    assert "move-forward" in capsys.readouterr().out
