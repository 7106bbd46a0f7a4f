"""The tests' headless browser: a page as Debian's Chromium draws it, and colour masks over its
screenshot. Shared by the viewer's tests and the documentation site's."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import cv2
import numpy as np

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def screenshot(html: Path, png: Path, fragment: str = "", size: tuple[int, int] = (1200, 800)) -> np.ndarray:
    """The page as headless Chromium draws it (software WebGL), as an RGB array."""
    assert CHROMIUM, "headless Chromium is needed (./setup.sh test installs Debian's chromium)"
    done = subprocess.run(
        [CHROMIUM, "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--hide-scrollbars", "--host-resolver-rules=MAP * ~NOTFOUND", f"--window-size={size[0]},{size[1]}",
         "--virtual-time-budget=30000", f"--screenshot={png}", html.resolve().as_uri() + fragment],
        capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and png.is_file(), done.stderr[-2000:]
    image = cv2.imread(str(png))
    assert image is not None
    return np.asarray(image[:, :, ::-1], dtype=np.int32)


def near(image: np.ndarray, hex_colour: str, tol: int = 40) -> np.ndarray:
    """Pixels within tol (per channel, shading included) of a colour: a boolean mask."""
    rgb = np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)])
    return np.all(np.abs(image - rgb) <= tol, axis=2)
