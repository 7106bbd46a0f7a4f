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
from afford.perception.scan_files import from_array, from_range_image, read_pcd, read_png_mm, read_scan, write_scan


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


def test_ranges_no_scanner_reads_are_refused_not_judged(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """1e30 m everywhere used to reach the model as ranges and be judged afforded everywhere. A
    range up to 10% past max_range (noise) is a return; one further is no reading of this scanner."""
    from afford.perception.scan_files import MAX_RANGE_SLACK

    a = np.full((720, 720), 2.0)
    a[5, 7] = 8.0 * (1 + MAX_RANGE_SLACK) - 1e-6  # just inside the slack: kept
    assert from_array(a).ranges[5, 7] == pytest.approx(8.8, abs=1e-5)
    a[5, 7] = 8.0 * (1 + MAX_RANGE_SLACK) + 1e-3
    with pytest.raises(ValueError, match=r"1 ranges lie beyond 8.8 m.*row 5, column 7: 8.801 m"):
        from_array(a)
    np.save(tmp_path / "huge.npy", np.full((720, 720), 1e30))
    assert main(["perceive", "complex", str(tmp_path / "huge.npy")]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'huge.npy'}: 518,400 ranges lie beyond 8.8 m" in err and len(err.strip().splitlines()) == 1
    # A range image of another shape is named by its file too (the error used to name no file).
    np.save(tmp_path / "small.npy", np.full((100, 100), 2.0))
    assert main(["perceive", "complex", str(tmp_path / "small.npy")]) == 2
    assert f"{tmp_path / 'small.npy'}: the model was learned with another robot or scanner" in capsys.readouterr().err
    assert main(["perceive", "complex", str(tmp_path / "small.npy"), "--any-robot"]) == 2
    assert f"{tmp_path / 'small.npy'}: the feature layout needs a 720 x 720 range image" in capsys.readouterr().err


def test_npy_headers_are_checked_before_any_data_is_read(tmp_path: Path) -> None:
    """An empty .npy used to raise EOFError, and one whose header claims 1e5 x 1e5 tried to
    allocate 75 GB; each is now named before anything is read."""
    empty = tmp_path / "empty.npy"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="empty.npy: not a .npy array"):
        read_scan(empty)
    big = tmp_path / "big.npy"
    with open(big, "wb") as f:
        np.lib.format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False, "shape": (100000, 100000)})
    with pytest.raises(ValueError, match=r"shape \(100000, 100000\).*at most 4096 x 4096"):
        read_scan(big)
    short = tmp_path / "short.npy"
    np.save(short, np.ones((720, 720)))
    short.write_bytes(short.read_bytes()[:-8])  # one value torn off
    with pytest.raises(ValueError, match=r"short.npy: its header promises 720 x 720 float64 values \(4,147,328 bytes"):
        read_scan(short)
    text = tmp_path / "strings.npy"
    np.save(text, np.array([["a", "b"], ["c", "d"]]))
    with pytest.raises(ValueError, match="expected a 2-D array of real metres"):
        read_scan(text)


def test_pcd_counts_and_points_must_match_an_organised_cloud(image: afford.RangeImage, tmp_path: Path) -> None:
    path = write_scan(tmp_path / "scan.pcd", from_range_image(image))
    head, body = path.read_bytes().split(b"DATA binary\n")
    two = tmp_path / "count.pcd"
    two.write_bytes(head.replace(b"COUNT 1 1 1", b"COUNT 1 2 1") + b"DATA binary\n" + body)
    with pytest.raises(ValueError, match="field 'y' has COUNT 2; expected COUNT 1 for x, y and z"):
        read_pcd(two)
    fewer = tmp_path / "points.pcd"
    fewer.write_bytes(head.replace(b"POINTS 518400", b"POINTS 1000") + b"DATA binary\n" + body)
    with pytest.raises(ValueError, match="POINTS 1000 but WIDTH x HEIGHT is 720 x 720 = 518400"):
        read_pcd(fewer)
    assert read_pcd(path).ranges.shape == (720, 720)  # the untouched file still reads


def test_npy_in_either_memory_order_reads_the_same_image(tmp_path: Path) -> None:
    """_read_npy reads the data after the header it checked; a Fortran-ordered file (fortran_order
    True) holds its values column by column and must come back as the same image."""
    a = np.linspace(0.5, 7.5, 720 * 720, dtype=np.float32).reshape(720, 720)
    np.save(tmp_path / "c.npy", a)
    np.save(tmp_path / "f.npy", np.asfortranarray(a))
    c, f = read_scan(tmp_path / "c.npy"), read_scan(tmp_path / "f.npy")
    np.testing.assert_array_equal(np.asarray(c.ranges), a)
    np.testing.assert_array_equal(np.asarray(f.ranges), a)
