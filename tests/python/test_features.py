"""The 35,100 range-image features: an independent numpy implementation of the same definitions
(afford/features.hpp) as an oracle, geometry (floor, wall, sphere: Figure 5.7), the grid subset
and batch paths, the layout, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import afford
from afford._core import (
    FeatureKind,
    FeatureLayout,
    FeatureLocation,
    extract_features,
    extract_features_batch,
    extract_grid_features,
)
from afford.bench.numpy_features import features as oracle

LAYOUT = FeatureLayout()


@pytest.fixture(scope="module")
def scans() -> list[afford.RangeImage]:
    world = afford.load_world("complex_arena")
    out = []
    for seed in (0, 1):
        cfg = afford.ScannerConfig()
        cfg.seed = seed
        out.append(world.robot.scan(cfg))
    world.set_robot_start(afford.RobotStart(0.0, 0.0, 0.6))
    out.append(world.robot.scan(afford.ScannerConfig()))
    return out


def test_core_equals_numpy_oracle(scans: list[afford.RangeImage]) -> None:
    for img in scans:
        mine = extract_features(img)
        ref = oracle(np.asarray(img.ranges), np.asarray(img.alphas), np.asarray(img.betas), img.max_range)
        dist = np.array([LAYOUT.locate(i).kind in (FeatureKind.MIN_RANGE, FeatureKind.MAX_RANGE,
                                                   FeatureKind.MEAN_RANGE) for i in range(LAYOUT.size)])
        np.testing.assert_allclose(mine[dist], ref[dist], rtol=1e-6, atol=1e-6)
        # Histograms are fractions of a grid's 144 pixels: allow a pixel on a bin edge to fall either way.
        diff = np.abs(mine[~dist] - ref[~dist])
        assert (diff < 1e-6).mean() > 0.999
        assert diff.max() <= 2 / 144 + 1e-6


def test_floor_wall_and_sphere_histograms(report: list[str]) -> None:
    """Figure 5.7: a floor patch puts its phi in one bin, a wall 90 degrees away, a sphere spreads."""
    cfg = afford.ScannerConfig()
    cfg.noise_sigma = 0.0
    wall = afford.World(afford.WorldSpec(objects=[afford.box("wall", (0.2, 8.0, 3.0), 2.6, 0.0)]))
    sphere = afford.World(afford.WorldSpec(objects=[afford.sphere("ball", 1.2, 1.6, 0.0)]))
    origin = afford.Pose([0.0, 0.0, 0.47])
    floor_img = afford.scan(afford.World(), origin, cfg)
    wall_img = afford.scan(wall, origin, cfg)
    ball_img = afford.scan(sphere, origin, cfg)
    phi = slice(21, 39)
    floor_all = extract_features(floor_img).reshape(900, 39)
    wall_all = extract_features(wall_img).reshape(900, 39)
    ball_all = extract_features(ball_img).reshape(900, 39)
    floor = floor_all[24 * 30 + 15, phi]  # low rows straight ahead: the floor
    # The wall's and the sphere's grids: where their scans differ from the bare floor's.
    # Wholly inside the wall: beams level or up (grid rows <= 14, beta < 0: no floor), and every beam returned (at the
    # silhouette a 2 x 2 block that mixes wall and no-return beams takes the block's mean angle with
    # the wall beams' range, a point off the plane: the thesis's averaging, faithfully kept).
    beams = np.asarray(wall_img.ranges)
    def all_returned(g: int) -> bool:
        return bool(np.isfinite(beams[24 * (g // 30):24 * (g // 30) + 24, 24 * (g % 30):24 * (g % 30) + 24]).all())
    wall_grids = [g for g in range(900)
                  if g // 30 <= 14 and not np.array_equal(wall_all[g], floor_all[g]) and all_returned(g)]
    ball_grids = [g for g in range(900) if not np.array_equal(ball_all[g], floor_all[g]) and ball_all[g, 1] < 1.7]
    spread = max(int((ball_all[g, phi] > 0).sum()) for g in ball_grids)
    report.append(f"phi histograms (10-deg bins): floor all in bin {floor.argmax()}; {len(wall_grids)} wall grids "
                  f"all in bins 8-9; {len(ball_grids)} sphere grids spread over up to {spread} bins, "
                  f"{int((ball_all[ball_grids][:, phi].sum(0) > 0).sum())} in all")
    assert floor[0] == pytest.approx(1.0)
    assert len(wall_grids) > 50
    for g in wall_grids:  # wholly on the wall: every normal at 90 deg, the edge between bins 8 and 9
        assert wall_all[g, phi][8] + wall_all[g, phi][9] == pytest.approx(1.0)
    assert len(ball_grids) > 20
    assert spread >= 4
    assert (ball_all[ball_grids][:, phi].sum(0) > 0).sum() >= 9  # the sphere shows half the phi range


def test_grid_subset_is_exactly_the_full_computation(scans: list[afford.RangeImage]) -> None:
    img = scans[0]
    full = extract_features(img).reshape(900, 39)
    grids = [0, 29, 450, 451, 899, 14 * 30 + 15]
    part = extract_grid_features(img, grids).reshape(len(grids), 39)
    np.testing.assert_array_equal(part, full[grids])


def test_batch_equals_one_by_one(scans: list[afford.RangeImage]) -> None:
    stack = np.stack([np.asarray(s.ranges) for s in scans[:2]])
    batch = extract_features_batch(stack, np.asarray(scans[0].alphas), np.asarray(scans[0].betas), 8.0)
    assert batch.shape == (2, 35100) and batch.dtype == np.float32
    np.testing.assert_array_equal(batch[1], extract_features(scans[1]))


def test_layout_maps_both_ways() -> None:
    assert LAYOUT.size == 35100 == 900 * (3 + 2 * 18)
    for i in (0, 1, 2, 3, 20, 21, 38, 39, 35099, 17 * 30 * 39 + 5 * 39 + 30):
        assert LAYOUT.index(LAYOUT.locate(i)) == i
    where = LAYOUT.locate(17 * 30 * 39 + 5 * 39 + 30)
    assert (where.grid_row, where.grid_col, where.kind, where.bin) == (17, 5, FeatureKind.PHI, 9)
    assert LAYOUT.name(17 * 30 * 39 + 5 * 39 + 30) == "g17_05.phi[09]"
    assert LAYOUT.bin_low_deg(FeatureKind.PHI, 9) == 90.0
    assert LAYOUT.index(FeatureLocation(0, 0, FeatureKind.THETA, 0)) == 3
    with pytest.raises(IndexError):
        LAYOUT.locate(35100)


def test_no_return_never_becomes_nan(scans: list[afford.RangeImage]) -> None:
    f = extract_features(scans[0]).reshape(900, 39)
    assert np.isfinite(f).all()
    sky = f[0]  # the top-left grid sees only sky
    assert list(sky[:3]) == [8.0, 8.0, 8.0] and not sky[3:].any()


def test_bad_arrays_are_value_errors(scans: list[afford.RangeImage]) -> None:
    img = scans[0]
    a, b = np.asarray(img.alphas), np.asarray(img.betas)
    good = np.asarray(img.ranges)[None]
    with pytest.raises(ValueError, match="float32"):
        extract_features_batch(good.astype(np.float64), a, b)
    with pytest.raises(ValueError, match=r"shape \(n, 720, 720\)"):
        extract_features_batch(good[:, :100], a, b)
    with pytest.raises(ValueError, match="C-contiguous"):
        extract_features_batch(np.asfortranarray(np.repeat(good, 2, 0)), a, b)
    bad = good.copy()
    bad[0, 5, 5] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        extract_features_batch(bad, a, b)
    small = afford.ScannerConfig()
    small.rows = small.cols = 100
    with pytest.raises(ValueError, match="720 x 720"):
        extract_features(afford.load_world("empty_arena").robot.scan(small))
    assert math.isinf(afford.NO_RETURN)


def test_the_layout_owns_the_beam_and_grid_geometry() -> None:
    """FeatureLayout is the one home of how beams, pixels and grids nest: a pixel is 2 x 2 beams,
    a grid pixels_per_grid pixels a side; Kurt3D's 720 x 720 scan is 360 x 360 pixels, 24 beams a
    grid side."""
    layout, scanner = afford.FeatureLayout(), afford.ScannerConfig()
    assert (layout.image_rows, layout.image_cols, layout.beams_per_grid) == (360, 360, 24)
    assert (layout.beam_rows, layout.beam_cols) == (720, 720) == (scanner.rows, scanner.cols)
    other = afford.FeatureLayout(10, 20, 18, 3)
    geometry = (other.image_rows, other.image_cols, other.beams_per_grid, other.beam_rows, other.beam_cols)
    assert geometry == (30, 60, 6, 60, 120) and other.beam_rows == other.grid_rows * other.beams_per_grid
