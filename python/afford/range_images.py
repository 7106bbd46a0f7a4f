"""Range images as pictures (OpenCV): grey levels as in the thesis's Figure 5.3 (nearer is darker),
or a colour map; beams with no return are black, as the unscanned band of Figure 6.6."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

from afford._core import RangeImage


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


def save_range_image(image: RangeImage, path: str | Path, colour: bool = False) -> Path:
    """Writes the range image as a PNG (grey, or colour-mapped); returns the path.

    Raises
    ------
    OSError
        When OpenCV cannot write the file.
    """
    import cv2

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), to_colour(image) if colour else to_grey(image)):
        raise OSError(f"could not write the range image to {out}")
    return out
