"""A small convolutional network over the band of the 30 x 30 grids where the behaviours' relevant
grids lie: every behaviour's chance of success from one scan, learned from the trials and their
mirror images (afford.learning.symmetry), an optional learner beside the SVMs (issue 26's "a
network on the grid tensor where it earns its place").

The grid tensor of a scan is its features read as (39 channels, 30 grid rows, 30 grid columns)
(FeatureLayout is grid-major, 39 features a grid: min, max and mean range, 18 theta and 18 phi
bins); the network sees grid rows ``BAND`` only (the floor ahead of the robot, where every
behaviour's relevant grids lie in the shipped model), so perception through it keeps the
scanner's band.

Training needs PyTorch (``pip install 'afford[network]'``); a trained network is plain arrays, saved
as one ``.npz`` without pickle, and decides with numpy alone, so driving with it needs no PyTorch.
Its answer on a scan is the mean of its output on the scan and, through the twins, on the scan's
mirror image, so it is the mirror image of itself by construction (as Mirror.model makes an SVM).
"""

from __future__ import annotations

import functools
import json
import math
import os
import time
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import FeatureLayout

#: The grid rows the network reads (begin, end): rows 15-29, the lower half of the scan. The shipped
#: model's relevant grids of every behaviour lie in rows 16-29.
BAND = (15, 30)

#: What a network's outputs are the chances of: each behaviour's success (the thesis's criterion),
#: or its staying clean (touching nothing that stays put); ``info["outcome"]``, success when absent.
OUTCOMES = ("success", "clean")

#: The format's name and version in every saved network (a file without them is refused).
FORMAT = "afford-grid-network"
FORMAT_VERSION = 1


@dataclass(frozen=True)
class NetworkConfig:
    """How a network is shaped and trained.

    ``width`` channels in the first two 3 x 3 convolutions and twice that in the third, each of the
    last two followed by 2 x 2 max pooling, then ``hidden`` units and one output per behaviour;
    ``dropout`` before both dense layers. AdamW (``lr`` at the peak of a one-cycle schedule,
    ``weight_decay``) for ``epochs`` passes over the trials and their mirror images in batches of
    ``batch``; of the training trials a share ``validation`` is held back, and the epoch whose
    network scores best on them (mean accuracy over the behaviours) is kept.
    """

    width: int = 32
    hidden: int = 64
    dropout: float = 0.3
    epochs: int = 30
    batch: int = 128
    lr: float = 2e-3
    weight_decay: float = 1e-3
    validation: float = 0.1

    def __post_init__(self) -> None:
        for name in ("width", "hidden", "epochs", "batch"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ValueError(f"network {name} must be a positive int, got {v!r}")
        for name, lo, hi in (("dropout", 0.0, 1.0), ("validation", 0.0, 0.5)):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and lo <= v < hi):
                raise ValueError(f"network {name} must be in [{lo}, {hi}), got {v!r}")
        for name in ("lr", "weight_decay"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"network {name} must be a finite number >= 0, got {v!r}")


def band_columns(layout: FeatureLayout | None = None, band: tuple[int, int] = BAND) -> npt.NDArray[np.intp]:
    """The feature columns of the grid rows in ``band`` (grid-major: a row's grids are contiguous)."""
    layout = layout if layout is not None else FeatureLayout()
    first = layout.grid_slice(band[0] * layout.grid_cols).start
    end = layout.grid_slice(band[1] * layout.grid_cols - 1).stop
    return np.arange(first, end, dtype=np.intp)


def band_mirror(layout: FeatureLayout | None = None, band: tuple[int, int] = BAND) -> npt.NDArray[np.intp]:
    """The mirror permutation within the band's columns: a mirrored scene's band features are
    ``band_features[:, P]`` (mirroring keeps a grid in its row)."""
    layout = layout if layout is not None else FeatureLayout()
    cols = band_columns(layout, band)
    moved = np.asarray(layout.mirror_permutation(), dtype=np.intp)[cols] - cols[0]
    if moved.min() < 0 or moved.max() >= cols.size:  # pragma: no cover - a layout property
        raise ValueError("the mirror permutation leaves the band")
    return np.asarray(moved, dtype=np.intp)


@functools.lru_cache(maxsize=4)
def _band_of(band: tuple[int, int]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """band_columns and band_mirror of the default layout, computed once per band (every decision
    of a network reads them)."""
    layout = FeatureLayout()
    return band_columns(layout, band), band_mirror(layout, band)


def _conv3(x: npt.NDArray[np.float32], w: npt.NDArray[np.float32], b: npt.NDArray[np.float32]) -> Any:
    """A 3 x 3 convolution with zero padding 1 of (n, c, h, w) by (o, c, 3, 3): torch's Conv2d, as one
    product of the 3 x 3 windows (n h w, c 9) with the weights (c 9, o)."""
    n, c, h, wd = x.shape
    p = np.zeros((n, c, h + 2, wd + 2), dtype=x.dtype)
    p[:, :, 1:-1, 1:-1] = x
    windows = np.lib.stride_tricks.sliding_window_view(p, (3, 3), axis=(2, 3))  # (n, c, h, w, 3, 3)
    cols = windows.transpose(0, 2, 3, 1, 4, 5).reshape(n * h * wd, c * 9)
    out = cols @ w.reshape(w.shape[0], c * 9).T + b
    return out.reshape(n, h, wd, -1).transpose(0, 3, 1, 2)


def _pool2(x: npt.NDArray[np.float32]) -> Any:
    """2 x 2 max pooling, stride 2, the odd last row or column dropped: torch's MaxPool2d(2)."""
    n, c, h, w = x.shape
    x = x[:, :, :h // 2 * 2, :w // 2 * 2]
    return x.reshape(n, c, h // 2, 2, w // 2, 2).max(axis=(3, 5))


@dataclass
class GridNetwork:
    """One trained network: its weights as arrays and what it reads.

    ``layers`` holds, in order, conv1 (w, b), conv2 (w, b), conv3 (w, b), dense1 (w, b) and
    dense2 (w, b), as torch keeps them; ``mean`` and ``std`` standardise each of the 39 channels;
    ``twins[k]`` is the output index of behaviour k's mirror twin.
    """

    behaviours: list[str]
    twins: list[int]
    mean: npt.NDArray[np.float32]
    std: npt.NDArray[np.float32]
    layers: list[npt.NDArray[np.float32]]
    band: tuple[int, int] = BAND
    config: NetworkConfig = field(default_factory=NetworkConfig)
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def outcome(self) -> str:
        """What the outputs are the chances of (OUTCOMES): success, unless the network was trained
        on the clean outcome."""
        return str(self.info.get("outcome", "success"))

    def tensor(self, X: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """Band features (n, band columns) or full features (n, 35,100) as the standardised grid
        tensor (n, 39, band rows, 30)."""
        X = np.asarray(X, dtype=np.float32)
        layout = FeatureLayout()
        rows = self.band[1] - self.band[0]
        columns = _band_of(tuple(self.band))[0]
        if X.ndim != 2 or X.shape[1] not in (columns.size, len(layout)):
            raise ValueError(f"a grid network reads features of shape (n, {len(layout)}) or its band's (n, "
                             f"{columns.size}), got {X.shape}")
        if X.shape[1] == len(layout):
            X = X[:, columns]
        if not np.isfinite(X).all():
            bad = np.argwhere(~np.isfinite(X))[0]
            raise ValueError(f"features hold NaN or infinite values (row {bad[0]}, band column {bad[1]})")
        T = X.reshape(len(X), rows, layout.grid_cols, -1).transpose(0, 3, 1, 2)
        return np.asarray((T - self.mean[None, :, None, None]) / self.std[None, :, None, None], dtype=np.float32)

    def logits(self, T: npt.NDArray[np.float32]) -> Any:
        """The network's outputs (n, behaviours) on standardised grid tensors, with numpy."""
        c1w, c1b, c2w, c2b, c3w, c3b, d1w, d1b, d2w, d2b = self.layers
        h = np.maximum(_conv3(T, c1w, c1b), 0)
        h = _pool2(np.maximum(_conv3(h, c2w, c2b), 0))
        h = _pool2(np.maximum(_conv3(h, c3w, c3b), 0))
        h = np.maximum(h.reshape(len(h), -1) @ d1w.T + d1b, 0)
        return h @ d2w.T + d2b

    def predict_proba(self, X: npt.ArrayLike, batch: int = 512) -> npt.NDArray[np.float64]:
        """Each behaviour's chance of success (n, behaviours): the mean of the network's on the scan
        and, read through the twins, on its mirror image."""
        columns, mirror = _band_of(tuple(self.band))
        X = np.asarray(X, dtype=np.float32)
        if X.ndim == 2 and X.shape[1] == len(FeatureLayout()):
            X = X[:, columns]
        out = np.empty((len(X), len(self.behaviours)))
        for i in range(0, len(X), batch):
            A = X[i:i + batch]
            both = _sigmoid(self.logits(self.tensor(np.concatenate([A, A[:, mirror]]))))  # scans, then mirrored
            out[i:i + batch] = 0.5 * (both[:len(A)] + both[len(A):][:, self.twins])
        return out

    def save(self, path: str | Path) -> Path:
        """One .npz (arrays only, no pickle) holding the weights and a JSON header, written whole or
        not at all (the name as given)."""
        path = Path(path)
        header = {"format": FORMAT, "version": FORMAT_VERSION, "behaviours": self.behaviours, "twins": self.twins,
                  "band": list(self.band), "config": asdict(self.config), "info": self.info}
        arrays: dict[str, Any] = {f"layer{k}": a for k, a in enumerate(self.layers)}
        arrays.update(header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8), mean=self.mean, std=self.std)
        part = path.with_name(path.name + ".part")  # a killed save leaves the old file, never a torn one
        with open(part, "wb") as f:
            np.savez(f, **arrays)
        os.replace(part, path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> GridNetwork:
        """A network saved by save(); raises ValueError naming the file for anything else."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                header = json.loads(bytes(z["header"]).decode())
                arrays = {k: np.asarray(z[k]) for k in z.files}
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, UnicodeDecodeError) as e:
            raise ValueError(f"{path}: not a grid network saved by afford ({e})") from None
        if not isinstance(header, dict) or header.get("format") != FORMAT:
            raise ValueError(f"{path}: not a grid network saved by afford (format {header.get('format')!r}, "
                             f"expected {FORMAT!r})" if isinstance(header, dict) else f"{path}: header is not a dict")
        if header.get("version") != FORMAT_VERSION:
            raise ValueError(f"{path}: grid network format version {header.get('version')!r}; this afford reads "
                             f"{FORMAT_VERSION}")
        layers = [arrays.get(f"layer{k}") for k in range(10)]
        if any(a is None for a in layers) or "mean" not in arrays or "std" not in arrays:
            raise ValueError(f"{path}: a grid network needs arrays layer0..layer9, mean and std")
        net = cls(list(header["behaviours"]), [int(t) for t in header["twins"]], arrays["mean"].astype(np.float32),
                  arrays["std"].astype(np.float32), [np.asarray(a, dtype=np.float32) for a in layers],
                  tuple(header["band"]), NetworkConfig(**header["config"]), dict(header.get("info", {})))
        _check_shapes(net, path)
        if net.outcome not in OUTCOMES:
            raise ValueError(f"{path}: a network of the outcome {net.outcome!r}; afford's networks learn "
                             f"{' or '.join(OUTCOMES)}")
        return net


def _check_shapes(net: GridNetwork, path: Path) -> None:
    """Refuses a network whose arrays do not chain (naming the file and the layer)."""
    c1w, c1b, c2w, c2b, c3w, c3b, d1w, d1b, d2w, d2b = net.layers
    rows = net.band[1] - net.band[0]
    flat = c3w.shape[0] * (rows // 4) * (FeatureLayout().grid_cols // 4)
    expected = [(c1w.shape[0], 39, 3, 3), (c1w.shape[0],), (c2w.shape[0], c1w.shape[0], 3, 3), (c2w.shape[0],),
                (c3w.shape[0], c2w.shape[0], 3, 3), (c3w.shape[0],), (d1w.shape[0], flat), (d1w.shape[0],),
                (len(net.behaviours), d1w.shape[0]), (len(net.behaviours),)]
    for k, (a, shape) in enumerate(zip(net.layers, expected, strict=True)):
        if a.shape != shape:
            raise ValueError(f"{path}: layer{k} has shape {a.shape}, expected {shape}")
    if net.mean.shape != (39,) or net.std.shape != (39,) or not (net.std > 0).all():
        raise ValueError(f"{path}: mean and std must be 39 channels' (std > 0)")
    if sorted(net.twins) != list(range(len(net.behaviours))):
        raise ValueError(f"{path}: twins must be a permutation of the {len(net.behaviours)} behaviours")


def _sigmoid(z: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    return np.asarray(0.5 * (1.0 + np.tanh(0.5 * np.asarray(z, dtype=np.float64))))


def ensemble_proba(networks: Sequence[GridNetwork], X: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The mean chance of success of several networks (the same behaviours, in the same order)."""
    if not networks:
        raise ValueError("an ensemble needs at least one network")
    names = networks[0].behaviours
    if any(n.behaviours != names for n in networks):
        raise ValueError("the networks of an ensemble must answer for the same behaviours in the same order")
    if len({n.outcome for n in networks}) > 1:
        raise ValueError("the networks of an ensemble must learn the same outcome, got "
                         + " and ".join(sorted({n.outcome for n in networks})))
    return np.asarray(np.mean([n.predict_proba(X) for n in networks], axis=0), dtype=np.float64)


def require_torch() -> Any:
    """The torch module, or an ImportError that says how to install it (training needs it; deciding does not)."""
    try:
        import torch
    except ImportError:
        raise ImportError("training a grid network needs PyTorch: pip install 'afford[network]'") from None
    return torch


def train_network(X: npt.ArrayLike, Y: npt.ArrayLike, behaviours: Sequence[str], twins: Sequence[int],
                  config: NetworkConfig | None = None, seed: int = 0,
                  progress: Callable[[int, float], None] | None = None) -> GridNetwork:
    """Trains one network on band features X (n, band columns) and successes Y (n, behaviours),
    with each trial's mirror image labelled by its twins' outcomes; ``progress(epoch, validation
    accuracy)`` after each epoch. Deterministic for a seed on one machine.

    Raises
    ------
    ValueError
        When X and Y do not match the band or each other, hold NaN, or a behaviour's outcomes are
        all one value.
    ImportError
        When PyTorch is not installed.
    """
    torch = require_torch()
    config = config if config is not None else NetworkConfig()
    X = np.asarray(X, dtype=np.float32)
    Y = np.asarray(Y, dtype=bool)
    names, twins = list(behaviours), [int(t) for t in twins]
    _check_training(X, Y, names, twins)
    mirror = band_mirror()
    rng = np.random.default_rng(seed)
    torch.manual_seed(seed)
    n_val = int(round(len(X) * config.validation))
    val = np.sort(rng.choice(len(X), n_val, replace=False)) if n_val else np.zeros(0, dtype=int)
    fit = np.setdiff1d(np.arange(len(X)), val)
    # The training set is the fit trials then their mirror images (2 * len(fit) examples), each
    # example gathered from X when its batch comes: X is not copied (48,000 trials: 3.4 GB).
    Yf = np.concatenate([Y[fit], Y[fit][:, twins]]).astype(np.float32)
    mean, std = _channel_stats(X, fit, mirror)
    shell = GridNetwork(names, twins, mean, std, [], BAND, config)
    net = _module(torch, config, len(names))
    Yt = torch.from_numpy(Yf)
    Tv, Tv_mirror = (torch.from_numpy(shell.tensor(A)) for A in (X[val], X[val][:, mirror]))
    n_examples = 2 * len(fit)
    steps = config.epochs * math.ceil(n_examples / config.batch)
    opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=config.lr, total_steps=steps) if config.lr > 0 else None
    loss_of = torch.nn.BCEWithLogitsLoss()
    best, best_state, curve = -1.0, None, []
    generator = torch.Generator().manual_seed(seed)
    t0 = time.perf_counter()
    for epoch in range(config.epochs):
        net.train()
        for b in torch.randperm(n_examples, generator=generator).split(config.batch):
            opt.zero_grad()
            loss_of(net(_examples(shell, X, fit, mirror, b.numpy())), Yt[b]).backward()
            opt.step()
            if sched is not None:
                sched.step()
        acc = float(np.mean((_torch_proba(torch, net, Tv, Tv_mirror, twins) > 0.5) == Y[val])) if n_val else epoch
        curve.append(acc)
        if acc > best:
            best, best_state = acc, _as_network(net, shell).layers
        if progress is not None:
            progress(epoch, acc)
    shell.layers = best_state if best_state is not None else _as_network(net, shell).layers
    shell.info = {"seed": seed, "trials": int(len(X)), "validation_trials": int(n_val),
                  "validation_curve": curve, "best_epoch": int(np.argmax(curve)) if curve else None,
                  "seconds": time.perf_counter() - t0}
    return shell


def _channel_stats(X: npt.NDArray[np.float32], fit: npt.NDArray[np.intp], mirror: npt.NDArray[np.intp],
                   chunk: int = 1024) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Each of the grid tensor's channels' mean and standard deviation (+ 1e-6) over the band's
    cells of the fit trials and their mirror images, summed in float64 a chunk of trials at a time."""
    rows, total = BAND[1] - BAND[0], None
    for i in range(0, len(fit), chunk):
        A = X[fit[i:i + chunk]]
        for B in (A, A[:, mirror]):
            T = B.reshape(-1, B.shape[1] // (rows * 30)).astype(np.float64)  # (trials * cells, channels)
            part = np.stack([T.sum(axis=0), np.square(T).sum(axis=0)])
            total = part if total is None else total + part
    assert total is not None  # fit holds trials (checked by the caller's outcomes)
    n = 2 * len(fit) * rows * 30
    mean = total[0] / n
    std = np.sqrt(np.maximum(total[1] / n - mean ** 2, 0.0))
    return mean.astype(np.float32), (std + 1e-6).astype(np.float32)


def _examples(shell: GridNetwork, X: npt.NDArray[np.float32], fit: npt.NDArray[np.intp],
              mirror: npt.NDArray[np.intp], batch: npt.NDArray[np.int64]) -> Any:
    """Training examples ``batch`` (indices into the fit trials then their mirror images) as one
    torch tensor of standardised grids."""
    A = X[fit[batch % len(fit)]]
    flipped = batch >= len(fit)
    A[flipped] = A[flipped][:, mirror]
    return require_torch().from_numpy(shell.tensor(A))


def _check_training(X: npt.NDArray[np.float32], Y: npt.NDArray[np.bool_], names: list[str], twins: list[int]) -> None:
    cols = band_columns().size
    if X.ndim != 2 or X.shape[1] != cols:
        raise ValueError(f"a grid network trains on the band's features, shape (n, {cols}), got {X.shape}")
    if Y.shape != (len(X), len(names)):
        raise ValueError(f"successes must be (trials, behaviours) = ({len(X)}, {len(names)}), got {Y.shape}")
    if sorted(twins) != list(range(len(names))) or any(twins[t] != k for k, t in enumerate(twins)):
        raise ValueError(f"twins must pair the {len(names)} behaviours (an involution), got {twins}")
    if not np.isfinite(X).all():
        bad = np.argwhere(~np.isfinite(X))[0]
        raise ValueError(f"features hold NaN or infinite values (trial {bad[0]}, band column {bad[1]})")
    for k, n in enumerate(names):
        if Y[:, k].all() or not Y[:, k].any():
            raise ValueError(f"{n}: every training trial {'succeeded' if Y[:, k].all() else 'failed'}; "
                             "learning needs both outcomes")


def _module(torch: Any, config: NetworkConfig, outputs: int) -> Any:
    nn, w = torch.nn, config.width
    rows = BAND[1] - BAND[0]
    return nn.Sequential(
        nn.Conv2d(39, w, 3, padding=1), nn.ReLU(),
        nn.Conv2d(w, w, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
        nn.Conv2d(w, 2 * w, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
        nn.Flatten(), nn.Dropout(config.dropout), nn.Linear(2 * w * (rows // 4) * (30 // 4), config.hidden), nn.ReLU(),
        nn.Dropout(config.dropout), nn.Linear(config.hidden, outputs))


def _torch_proba(torch: Any, net: Any, T: Any, T_mirror: Any, twins: list[int]) -> npt.NDArray[np.float64]:
    """predict_proba's answer computed by the torch module (validation during training)."""
    net.eval()
    with torch.no_grad():
        p = torch.sigmoid(net(T)).double().numpy()
        pm = torch.sigmoid(net(T_mirror)).double().numpy()[:, twins]
    return np.asarray(0.5 * (p + pm))


def _as_network(net: Any, shell: GridNetwork) -> GridNetwork:
    """The torch module's weights as a GridNetwork (arrays copied)."""
    layers = [p.detach().cpu().numpy().astype(np.float32).copy() for p in net.parameters()]
    return GridNetwork(shell.behaviours, shell.twins, shell.mean, shell.std, layers, shell.band, shell.config)
