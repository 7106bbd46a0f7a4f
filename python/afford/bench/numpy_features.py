"""The range-image features in plain numpy, vectorised: the oracle the tests hold the C++ core to
and the baseline `afford bench features` measures it against. Never used by the package itself."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt


def features(ranges: npt.NDArray[np.float32], alphas: npt.NDArray[np.float64], betas: npt.NDArray[np.float64],
             max_range: float) -> npt.NDArray[np.float64]:
    """The 35,100 features of a 720 x 720 range image by the definitions of afford/features.hpp."""
    valid = np.isfinite(ranges)
    count = valid.reshape(360, 2, 360, 2).sum(axis=(1, 3))
    # The core sums in float32 as it averages; mirror that so the oracle checks definitions, not rounding.
    sums = np.where(valid, ranges, np.float32(0)).reshape(360, 2, 360, 2)
    s32 = ((sums[:, 0, :, 0] + sums[:, 0, :, 1]) + sums[:, 1, :, 0]) + sums[:, 1, :, 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        down = np.where(count > 0, (s32 / count.astype(np.float32)).astype(np.float32), np.inf).astype(np.float64)
    a = 0.5 * (alphas[0::2] + alphas[1::2])
    b = 0.5 * (betas[0::2] + betas[1::2])
    A, B = np.meshgrid(a, b)
    has = np.isfinite(down)
    P = np.stack([np.sin(A) * np.cos(B), np.cos(A), -np.sin(A) * np.sin(B)], -1) * np.where(has, down, 0)[..., None]
    # Neighbours: right, up, left, down (counter-clockwise pairs), with validity.
    def shift(x: npt.NDArray[np.float64], di: int, dj: int, fill: float) -> npt.NDArray[np.float64]:
        out = np.full_like(x, fill)
        src = x[max(0, di):x.shape[0] + min(0, di), max(0, dj):x.shape[1] + min(0, dj)]
        out[max(0, -di):x.shape[0] + min(0, -di), max(0, -dj):x.shape[1] + min(0, -dj)] = src
        return out
    offsets = [(0, 1), (-1, 0), (0, -1), (1, 0)]
    Q = [shift(P, di, dj, 0.0) for di, dj in offsets]
    V = [shift(has.astype(float), di, dj, 0.0) > 0 for di, dj in offsets]
    N = np.zeros_like(P)
    pairs = np.zeros(has.shape, int)
    for k in range(4):
        nxt = (k + 1) % 4
        ok = V[k] & V[nxt]
        N += np.where(ok[..., None], np.cross(Q[k] - P, Q[nxt] - P), 0)
        pairs += ok
    length = np.linalg.norm(N, axis=-1)
    has_n = has & (pairs > 0) & (length > 0)
    N = N / np.where(length > 0, length, 1)[..., None]
    N = np.where((np.sum(N * P, -1) > 0)[..., None], -N, N)
    phi = np.degrees(np.arccos(np.clip(N[..., 2], -1, 1)))
    theta = np.degrees(np.arctan2(N[..., 1], -N[..., 0] + 0.0))
    feats = np.zeros((30, 30, 39))
    for gr in range(30):
        for gc in range(30):
            sl = (slice(12 * gr, 12 * gr + 12), slice(12 * gc, 12 * gc + 12))
            d, h, hn = down[sl], has[sl], has_n[sl]
            f = feats[gr, gc]
            if h.any():
                f[0], f[1], f[2] = d[h].min(), d[h].max(), d[h].mean()
            else:
                f[0:3] = max_range
            if hn.any():
                tb = np.minimum(17, ((theta[sl][hn] + 180) / 20).astype(int))
                pb = np.minimum(17, (phi[sl][hn] / 10).astype(int))
                f[3:21] = np.bincount(tb, minlength=18) / hn.sum()
                f[21:39] = np.bincount(pb, minlength=18) / hn.sum()
    return feats.reshape(-1)
