"""Range images as pictures (OpenCV): grey levels as in the thesis's Figure 5.3 (nearer is darker),
or a colour map; beams with no return are black, as the unscanned band of Figure 6.6. Grids of the
feature layout drawn over them, and the grids that look at the space a behaviour sweeps."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
import numpy.typing as npt

from afford._core import (
    Behaviour,
    FeatureLayout,
    RangeImage,
    RobotDescription,
    RobotStart,
    ScannerConfig,
    SweptFootprint,
    World,
    WorldSpec,
)


def to_grey(image: RangeImage) -> npt.NDArray[np.uint8]:
    """8-bit grey levels: 0 m black .. max_range white; no return black."""
    r = np.asarray(image.ranges)
    grey = np.clip(r / image.max_range, 0.0, 1.0) * 255.0
    grey[~np.isfinite(r)] = 0.0
    return np.asarray(grey.round(), dtype=np.uint8)


def to_colour(image: RangeImage) -> npt.NDArray[np.uint8]:
    """BGR colours of OpenCV's TURBO map over 0 m .. max_range; no return black."""
    import cv2

    colour = cv2.applyColorMap(to_grey(image), cv2.COLORMAP_TURBO)
    colour[~np.isfinite(np.asarray(image.ranges))] = 0
    return np.asarray(colour, dtype=np.uint8)


def write_png(picture: npt.NDArray[np.uint8] | npt.NDArray[np.uint16], path: str | Path, what: str) -> Path:
    """Writes a picture (8-bit, or 16-bit grey) with OpenCV, making its folder; ValueError unless the
    path ends in .png, OSError naming `what` and the path if it cannot be written."""
    import cv2

    out = png_path(path, what)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        written = cv2.imwrite(str(out), picture)
    except cv2.error as e:  # OpenCV's own refusal, e.g. a device file in the way
        raise OSError(f"could not write the {what} to {out}: {str(e).strip().splitlines()[-1]}") from None
    if not written:
        raise OSError(f"could not write the {what} to {out}")
    return out


def png_path(path: str | Path, what: str) -> Path:
    """The path of a PNG to write; ValueError unless it ends in .png (OpenCV picks its encoder by
    the suffix, and raised on any other)."""
    out = Path(path)
    if out.suffix.lower() != ".png":
        raise ValueError(f"the {what} is written as PNG: its path must end in .png, got {str(out)!r}")
    return out


def save_range_image(image: RangeImage, path: str | Path, colour: bool = False) -> Path:
    """Writes the range image as a PNG (grey, or colour-mapped); returns the path.

    Raises
    ------
    OSError
        When OpenCV cannot write the file.
    """
    return write_png(to_colour(image) if colour else to_grey(image), path, "range image")


def grid_overlay(image: RangeImage, grids: Iterable[int], layout: FeatureLayout | None = None,
                 colour_bgr: tuple[int, int, int] = (0, 140, 255)) -> npt.NDArray[np.uint8]:
    """The range image in grey with the layout's grid lattice, and the given grids
    (``grid_row * grid_cols + grid_col``) tinted and outlined, as in Figure 6.5 over Figure 5.3.

    Raises
    ------
    ValueError
        When a grid index is outside the layout, or the image does not match it.
    """
    import cv2

    layout = layout if layout is not None else FeatureLayout()
    if image.rows != layout.beam_rows or image.cols != layout.beam_cols:
        raise ValueError(f"a {image.rows} x {image.cols} range image does not match the layout's "
                         f"{layout.beam_rows} x {layout.beam_cols}")
    n = layout.grid_rows * layout.grid_cols
    chosen = sorted(set(int(g) for g in grids))
    bad = [g for g in chosen if not 0 <= g < n]
    if bad:
        raise ValueError(f"grid indices must be in [0, {n}), got {bad[:5]}")
    out = cv2.cvtColor(to_grey(image), cv2.COLOR_GRAY2BGR)
    step = layout.beams_per_grid
    tint = out.copy()
    for g in chosen:
        r, c = divmod(g, layout.grid_cols)
        cv2.rectangle(tint, (c * step, r * step), ((c + 1) * step - 1, (r + 1) * step - 1), colour_bgr, -1)
    out = cv2.addWeighted(tint, 0.45, out, 0.55, 0.0)
    lattice = (90, 90, 90)
    for k in range(1, layout.grid_cols):
        out[:, k * step] = lattice
    for k in range(1, layout.grid_rows):
        out[k * step, :] = lattice
    for g in chosen:
        r, c = divmod(g, layout.grid_cols)
        cv2.rectangle(out, (c * step, r * step), ((c + 1) * step - 1, (r + 1) * step - 1), colour_bgr, 1)
    return np.asarray(out, dtype=np.uint8)


def save_grid_overlay(image: RangeImage, grids: Iterable[int], path: str | Path,
                      layout: FeatureLayout | None = None) -> Path:
    """Writes grid_overlay() as a PNG; returns the path.

    Raises
    ------
    OSError
        When OpenCV cannot write the file.
    """
    return write_png(grid_overlay(image, grids, layout), path, "grid overlay")


def footprint_grids(behaviour: Behaviour, robot: RobotDescription | None = None,
                    config: ScannerConfig | None = None, layout: FeatureLayout | None = None,
                    spacing: float = 0.02) -> list[int]:
    """The grids whose beams see the ground that the robot's footprint sweeps performing
    ``behaviour`` in free space, as seen from the start: its length x width rectangle along the
    free-space path, sampled every ``spacing`` metres, outside the rectangle it starts on.

    A geometric reference for the relevant grids that learning finds (Figure 6.5): what stands in
    the way of a behaviour stands on this ground.
    """
    robot = robot if robot is not None else RobotDescription.kurt3d()
    config = config if config is not None else ScannerConfig()
    layout = layout if layout is not None else FeatureLayout()
    world = World(WorldSpec(robot=RobotStart()), robot)
    to_scanner = world.robot.scanner_frame().inverse()
    path = np.asarray(world.robot.perform(behaviour).path)
    ground = SweptFootprint.of(robot, path).samples(spacing)
    # Under the robot at the start: hidden by its own body.
    ground = ground[~SweptFootprint.of(robot, path[:1]).holds(ground)]
    grids: set[int] = set()
    for gx, gy in ground:
        beam = config.beam_towards(to_scanner.apply((gx, gy, 0.0)))
        if beam is not None:
            grids.add(layout.grid_of_beam(*beam))
    return sorted(grids)
