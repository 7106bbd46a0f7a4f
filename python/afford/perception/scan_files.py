"""Range images from files and arrays, so that a learned model can judge a scan afford did not
simulate (a real Kurt3D, another pitching scanner, a depth camera remapped to its angles).

A range image here is what ``Robot.scan()`` returns: rows step the pitch angle beta from
``beta_min`` (row 0, up) to ``beta_max`` (down), columns step the mirror angle alpha from
``alpha_min`` (column 0, left) to ``alpha_max`` (right); a beam (alpha, beta) points along
``(sin a cos b, cos a, -sin a sin b)`` in the scanner frame (x forward, y left, z up; see
afford/scanner.hpp). The defaults are Kurt3D's SICK scanner: 720 x 720 beams, alpha 0-180 deg,
beta -82.8 to +82.8 deg, 8 m. No return is +inf.

Readers:

* :func:`from_array`: a (rows, cols) array of metres; NaN, +-inf, 0 and negative values are no
  return (a range a little beyond ``max_range``, as range noise can give, is still a return; one
  more than MAX_RANGE_SLACK beyond it is no reading of this scanner, and the image is refused).
* :func:`read_png_mm`: a 16-bit greyscale PNG of millimetres, 0 = no return.
* :func:`read_pcd`: an organised PCD file (``WIDTH`` = cols, ``HEIGHT`` = rows, fields x y z in
  metres in the scanner frame, ``DATA ascii`` or ``binary``): ranges are the points' distances,
  and each point must lie along its own beam (within ``tolerance_deg``), or the file does not
  follow this scanner's geometry and is refused.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import FeatureLayout, ScannerConfig, extract_features_batch

#: The least share of beams that must return for a range image to be judged: a level Kurt3D scan
#: sees the ground alone in 44% of its beams (more with anything around), so an image below this is
#: not of this scanner's geometry, or is broken (all NaN, all zeros).
MIN_RETURN_SHARE = 0.10
#: How far beyond the scanner's max_range (as a share of it) a finite range may lie: range noise
#: (Kurt3D's sigma is 0.25 cm) reaches a little beyond it, millimetres read as metres or a
#: corrupted file much further.
MAX_RANGE_SLACK = 0.10
#: The largest range image read from a file, per side (beams): Kurt3D's is 720 x 720.
MAX_SIDE = 4096


@dataclass
class ScanArray:
    """A range image read from elsewhere: ranges (rows, cols) float32 metres, +inf = no return, and
    the geometry of its beams."""

    ranges: npt.NDArray[np.float32]
    config: ScannerConfig

    @property
    def alphas(self) -> list[float]:
        return [self.config.alpha(j) for j in range(self.config.cols)]

    @property
    def betas(self) -> list[float]:
        return [self.config.beta(i) for i in range(self.config.rows)]

    def features(self, layout: FeatureLayout | None = None) -> npt.NDArray[np.float32]:
        """The feature vector (float32), as ``extract_features`` gives for a simulated scan."""
        layout = layout if layout is not None else FeatureLayout()
        rows, cols = layout.beam_rows, layout.beam_cols
        if self.ranges.shape != (rows, cols):
            raise ValueError(f"the feature layout needs a {rows} x {cols} range image, got "
                             f"{self.ranges.shape[0]} x {self.ranges.shape[1]}")
        share = float(np.mean(np.isfinite(self.ranges)))
        if share < MIN_RETURN_SHARE:
            raise ValueError(f"only {share:.1%} of the range image's beams returned (finite, positive ranges): "
                             f"at least {MIN_RETURN_SHARE:.0%} must (a level Kurt3D scan sees the ground alone in "
                             "44% of its beams); is it all NaN, zeros or no-return?")
        out = extract_features_batch(np.ascontiguousarray(self.ranges[None]), self.alphas, self.betas,
                                     self.config.max_range, layout)
        return np.asarray(out[0])


def _config(rows: int, cols: int, config: ScannerConfig | None) -> ScannerConfig:
    """The geometry of an image of rows x cols beams: the given config's angles and range (Kurt3D's
    by default), the whole image as its band."""
    c = copy.copy(config) if config is not None else ScannerConfig()
    c.rows, c.cols, c.row_begin, c.row_end = rows, cols, 0, -1
    c.validate()
    return c


def from_array(ranges: Any, config: ScannerConfig | None = None) -> ScanArray:
    """A range image from a (rows, cols) array of metres (any real dtype).

    Raises
    ------
    ValueError
        For an array that is not two-dimensional and real.
    """
    a = np.asarray(ranges)
    if a.ndim != 2 or a.dtype.kind not in "fiu" or min(a.shape) < 2:
        raise ValueError(f"a range image must be a 2-D array of real metres (rows, cols), got shape {a.shape} "
                         f"and dtype {a.dtype}")
    c = _config(a.shape[0], a.shape[1], config)
    r = a.astype(np.float64)
    with np.errstate(invalid="ignore"):
        none = ~np.isfinite(r) | (r <= 0)
    limit = c.max_range * (1 + MAX_RANGE_SLACK)
    far = ~none & (r > limit)
    if far.any():
        i, j = np.argwhere(far)[0]
        raise ValueError(f"{int(far.sum()):,} ranges lie beyond {limit:g} m, the scanner's max_range {c.max_range:g} m "
                         f"and {MAX_RANGE_SLACK:.0%}; the first at row {i}, column {j}: {r[i, j]:.6g} m. Expected "
                         "metres (no return as inf, NaN or 0), as this scanner reads them")
    out = np.where(none, np.inf, r).astype(np.float32)
    return ScanArray(out, c)


def read_png_mm(path: str | Path, config: ScannerConfig | None = None) -> ScanArray:
    """A range image from a 16-bit greyscale PNG of millimetres (0 = no return).

    Raises
    ------
    ValueError
        When the file is not a single-channel 16-bit PNG.
    FileNotFoundError
        When it does not exist.
    """
    import cv2

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no range image file {path}")
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None or image.ndim != 2 or image.dtype != np.uint16:
        what = "unreadable" if image is None else f"{image.dtype} with shape {image.shape}"
        raise ValueError(f"{path}: expected a single-channel 16-bit PNG of millimetres, got {what}")
    return from_array(np.where(image == 0, np.inf, image.astype(np.float64) / 1000.0), config)


def write_png_mm(path: str | Path, ranges: npt.NDArray[Any]) -> Path:
    """Writes ranges (metres; no return as +inf) as a 16-bit PNG of millimetres (0 = no return);
    ranges beyond 65.534 m are refused."""
    from afford.perception.range_images import write_png

    r = np.asarray(ranges, dtype=np.float64)
    finite = np.isfinite(r)
    if np.any(r[finite] > 65.534) or np.any(r[finite] < 0):
        raise ValueError("a 16-bit PNG of millimetres holds ranges in [0, 65.534] m")
    mm = np.where(finite, np.round(r * 1000.0), 0).astype(np.uint16)
    return write_png(mm, path, "range image")


def _numbers(tokens: list[str]) -> bool:
    try:
        [float(v) for v in tokens]
    except ValueError:
        return False
    return True


def read_pcd(path: str | Path, config: ScannerConfig | None = None, tolerance_deg: float = 1.0) -> ScanArray:
    """A range image from an organised PCD file of scanner-frame points (see the module's notes).

    Raises
    ------
    ValueError
        Naming what was expected: an unorganised cloud (HEIGHT 1), missing x/y/z fields, a DATA
        format other than ascii or binary, a truncated body, or points off their beams.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no PCD file {path}")
    raw = path.read_bytes()
    header, offset = _pcd_header(path, raw)
    fields, dtype, width, height = _pcd_layout(path, header)
    xyz = _pcd_points(path, raw[offset:], header["DATA"][0].lower(), fields, dtype, width * height)
    xyz = xyz.reshape(height, width, 3)
    r = np.linalg.norm(xyz, axis=-1)
    scan = from_array(np.where(np.isfinite(r), r, np.inf), config)
    # Every return must lie along its own beam: the file follows this scanner's geometry.
    c = scan.config
    ok = np.isfinite(scan.ranges)
    if ok.any():
        d = np.asarray(c.directions())
        cosang = np.sum(d[ok] * xyz[ok], -1) / r[ok]
        worst = math.degrees(float(np.arccos(np.clip(cosang.min(), -1.0, 1.0))))
        if worst > tolerance_deg:
            raise ValueError(f"{path}: a point lies {worst:.1f} deg off its beam; expected row 0 at beta "
                             f"{math.degrees(c.beta_min):.1f} deg (up), column 0 at alpha "
                             f"{math.degrees(c.alpha_min):.1f} deg (left), points in the scanner frame "
                             f"(x forward, y left, z up)")
    return scan


def _pcd_header(path: Path, raw: bytes) -> tuple[dict[str, list[str]], int]:
    """A PCD file's header lines by key (upper case), up to its DATA line, and where the body begins."""
    header: dict[str, list[str]] = {}
    offset = 0
    while True:
        end = raw.find(b"\n", offset)
        if end < 0:
            raise ValueError(f"{path}: the PCD header has no DATA line")
        line = raw[offset:end].decode("ascii", errors="replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        header[key.upper()] = values
        if key.upper() == "DATA":
            break
    return header, offset


def _pcd_layout(path: Path, header: dict[str, list[str]]) -> tuple[list[str], np.dtype[Any], int, int]:
    """The fields, the numpy dtype of one point, and the cloud's WIDTH and HEIGHT, checked: an
    organised cloud with x, y and z among its fields, one point per beam."""
    try:
        fields = header["FIELDS"]
        sizes = [int(v) for v in header["SIZE"]]
        types = header["TYPE"]
        counts = [int(v) for v in header.get("COUNT", ["1"] * len(fields))]
        width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
    except (KeyError, ValueError, IndexError) as e:
        raise ValueError(f"{path}: the PCD header lacks or garbles {e}: expected FIELDS, SIZE, TYPE, WIDTH, "
                         f"HEIGHT") from e
    if height < 2:
        raise ValueError(f"{path}: an unorganised point cloud (HEIGHT {height}); expected an organised one with "
                         f"HEIGHT = rows and WIDTH = columns of the scan")
    if not {"x", "y", "z"} <= set(fields):
        raise ValueError(f"{path}: fields {fields}; expected x, y and z")
    kinds = {("F", 4): "<f4", ("F", 8): "<f8", ("U", 1): "u1", ("U", 2): "<u2", ("U", 4): "<u4", ("I", 1): "i1",
             ("I", 2): "<i2", ("I", 4): "<i4"}
    if not len(fields) == len(sizes) == len(types) == len(counts):
        raise ValueError(f"{path}: the PCD header gives {len(fields)} FIELDS, {len(sizes)} SIZE, {len(types)} TYPE "
                         f"and {len(counts)} COUNT values; expected one of each per field")
    for f, t, size, count in zip(fields, types, sizes, counts, strict=True):
        if (t.upper(), size) not in kinds or count < 1:
            raise ValueError(f"{path}: field {f!r} has TYPE {t} SIZE {size} COUNT {count}; expected TYPE F (SIZE 4 "
                             f"or 8), U or I (SIZE 1, 2 or 4) and COUNT >= 1")
    if width < 1 or height < 1 or width > MAX_SIDE or height > MAX_SIDE:
        raise ValueError(f"{path}: WIDTH {width} x HEIGHT {height}; expected 1 .. {MAX_SIDE} each")
    for f, count in zip(fields, counts, strict=True):
        if f in ("x", "y", "z") and count != 1:
            raise ValueError(f"{path}: field {f!r} has COUNT {count}; expected COUNT 1 for x, y and z (one "
                             "coordinate per point)")
    if "POINTS" in header:
        try:
            points_n = int(header["POINTS"][0])
        except (ValueError, IndexError) as e:
            raise ValueError(f"{path}: POINTS {' '.join(header['POINTS'])!r} is not a count of points") from e
        if points_n != width * height:
            raise ValueError(f"{path}: POINTS {points_n} but WIDTH x HEIGHT is {width} x {height} = "
                             f"{width * height}; an organised cloud has one point per beam")
    dtype = np.dtype([(f, kinds[(t.upper(), s)], (c,)) if c > 1 else (f, kinds[(t.upper(), s)])
                      for f, s, t, c in zip(fields, sizes, types, counts, strict=True)])
    return fields, dtype, width, height


def _pcd_points(path: Path, body: bytes, fmt: str, fields: list[str], dtype: np.dtype[Any], n: int
                ) -> npt.NDArray[np.float64]:
    """The n points' x, y and z (n, 3) from a PCD body in ascii or binary."""
    if fmt == "binary":
        body = body[:n * dtype.itemsize]
        if len(body) < n * dtype.itemsize:
            raise ValueError(f"{path}: the binary body holds {len(body)} bytes, {n * dtype.itemsize} expected "
                             f"({n} points)")
        points = np.frombuffer(body, dtype=dtype)
        xyz = np.stack([points[f].astype(np.float64) for f in ("x", "y", "z")], -1)
    elif fmt == "ascii":
        lines = body.decode("ascii", errors="replace").split("\n")
        tokens = [line.split() for line in lines if line.strip()]
        if len(tokens) < n:
            raise ValueError(f"{path}: {len(tokens)} ascii points, {n} expected")
        try:
            table = np.array([[float(v) for v in r] for r in tokens[:n]])
        except ValueError as e:
            bad = next(k for k, r in enumerate(tokens[:n]) if len(r) != len(tokens[0]) or not _numbers(r))
            raise ValueError(f"{path}: ascii point {bad} ({' '.join(tokens[bad])[:60]!r}) is not "
                             f"{len(fields)} numbers") from e
        cols = {f: k for k, f in enumerate(fields)}
        xyz = table[:, [cols["x"], cols["y"], cols["z"]]]
    else:
        raise ValueError(f"{path}: DATA {fmt}; expected ascii or binary (binary_compressed is not read)")
    return xyz


def write_pcd(path: str | Path, scan: ScanArray) -> Path:
    """Writes a scan as an organised binary PCD of scanner-frame points (NaN where no return)."""
    d = np.asarray(scan.config.directions())
    r = np.where(np.isfinite(scan.ranges), scan.ranges, np.nan).astype(np.float64)
    xyz = (d * r[..., None]).astype(np.float32)
    h, w = scan.ranges.shape
    head = (f"# .PCD v0.7 - afford range image\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            f"WIDTH {w}\nHEIGHT {h}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {w * h}\nDATA binary\n")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(head.encode("ascii") + xyz.tobytes())
    return out


def _read_npy(path: Path) -> npt.NDArray[Any]:
    """A .npy range image, its header checked before any data is read: a 2-D real array of at most
    MAX_SIDE x MAX_SIDE whose data the file holds in full."""
    if not path.is_file():
        raise FileNotFoundError(f"no range image file {path}")
    fmt = np.lib.format
    with open(path, "rb") as f:
        try:
            version = fmt.read_magic(f)
            header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
            shape, fortran, dtype = header(f)
        except (ValueError, OSError, EOFError) as e:  # empty, truncated or foreign: numpy says which
            raise ValueError(f"{path}: not a .npy array ({e})") from e
        if len(shape) != 2 or dtype.kind not in "fiu" or dtype.hasobject or not all(1 <= n <= MAX_SIDE for n in shape):
            raise ValueError(f"{path}: a .npy of shape {shape} and dtype {dtype}; expected a 2-D array of real "
                             f"metres, at most {MAX_SIDE} x {MAX_SIDE}")
        count = int(np.prod(shape))
        data = f.read(count * dtype.itemsize)  # the header is read once; the data follows it
        if len(data) < count * dtype.itemsize:
            need, size = f.tell() - len(data) + count * dtype.itemsize, path.stat().st_size
            raise ValueError(f"{path}: its header promises {shape[0]} x {shape[1]} {dtype} values ({need:,} bytes "
                             f"in all) but the file holds {size:,} bytes")
    return np.frombuffer(data, dtype=dtype, count=count).reshape(shape, order="F" if fortran else "C")


def read_scan(path: str | Path, config: ScannerConfig | None = None) -> ScanArray:
    """A range image from a .npy (metres), .png (16-bit millimetres) or .pcd (organised) file.

    Raises
    ------
    ValueError
        For any other suffix, naming the three.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npy":
        array = _read_npy(path)
        try:
            return from_array(array, config)
        except ValueError as e:  # what is wrong with the values: say which file holds them
            raise ValueError(f"{path}: {e}") from e
    if suffix == ".png":
        return read_png_mm(path, config)
    if suffix == ".pcd":
        return read_pcd(path, config)
    raise ValueError(f"{path}: expected a .npy array of metres, a 16-bit .png of millimetres or an organised .pcd")


def write_scan(path: str | Path, scan: ScanArray) -> Path:
    """Writes a range image as .npy (float32 metres, +inf = no return), .png (16-bit millimetres)
    or .pcd (organised binary), by the path's suffix."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npy":
        path.parent.mkdir(parents=True, exist_ok=True)
        np.save(path, scan.ranges)
        return path
    if suffix == ".png":
        return write_png_mm(path, scan.ranges)
    if suffix == ".pcd":
        return write_pcd(path, scan)
    raise ValueError(f"{path}: expected a .npy, .png or .pcd path")


def from_range_image(image: Any) -> ScanArray:
    """A simulated scan (``RangeImage``) as a ScanArray with the same geometry."""
    c = ScannerConfig()
    c.rows, c.cols, c.max_range = image.rows, image.cols, image.max_range
    # The end angles, clamped against a last-bit excess of pi (alpha) or pi/2 (beta).
    c.alpha_min, c.alpha_max = (min(max(float(v), 0.0), math.pi) for v in (image.alphas[0], image.alphas[-1]))
    c.beta_min, c.beta_max = (min(max(float(v), -math.pi / 2), math.pi / 2) for v in (image.betas[0], image.betas[-1]))
    return ScanArray(np.array(image.ranges, dtype=np.float32), c)
