"""``afford bench relieff``: afford's ReliefF on the thesis's problem size (2,000 x 35,100, k = 10)
on two cores, and skrebate's ReliefF on the same kind of data side by side: on a subsample (its
cost grows as n^2 d; the full size would take hours), extrapolated to the full size by that law,
and afford on the very same subsample for a like-for-like ratio."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import numpy.typing as npt

from afford.learning import ReliefF


def _data(n: int, d: int, seed: int = 0) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.int64]]:
    """Features in [0, 1) with a few informative columns, as float32 like the exploration store's."""
    rng = np.random.default_rng(seed)
    X = rng.random((n, d), dtype=np.float32)
    y = ((X[:, 0] + 0.5 * X[:, 1] + 0.3 * rng.random(n)) > 0.9).astype(np.int64)
    return X, y


def run(n: int = 2000, d: int = 35100, k: int = 10, jobs: int = 2, skrebate_n: int = 250, skrebate_d: int = 3510
        ) -> dict[str, Any]:
    X, y = _data(n, d)
    t = time.perf_counter()
    ReliefF(n_neighbors=k, n_jobs=jobs).fit(X, y)
    afford_s = time.perf_counter() - t
    out: dict[str, Any] = {"suite": "relieff", "n": n, "d": d, "k": k, "jobs": jobs, "afford_s": afford_s,
                           "goal_s": 5.0}
    try:
        import skrebate
    except ImportError:
        out["skrebate"] = "not installed (pip install skrebate): no side-by-side figure"
        return out
    Xs, ys = X[:skrebate_n, :skrebate_d].astype(np.float64), y[:skrebate_n]
    t = time.perf_counter()
    theirs = skrebate.ReliefF(n_neighbors=k, n_features_to_select=10, n_jobs=jobs).fit(Xs, ys).feature_importances_
    sk_s = time.perf_counter() - t
    t = time.perf_counter()
    mine = ReliefF(n_neighbors=k, n_jobs=jobs).fit(Xs, ys).feature_importances_
    afford_small_s = time.perf_counter() - t
    scale = (n / skrebate_n) ** 2 * (d / skrebate_d)
    out.update({"skrebate_n": skrebate_n, "skrebate_d": skrebate_d, "skrebate_s": sk_s,
                "afford_s_at_skrebate_size": afford_small_s, "speedup_at_skrebate_size": sk_s / afford_small_s,
                "skrebate_s_at_full_size": sk_s * scale, "scaling": "n^2 d",
                "speedup_at_full_size": sk_s * scale / afford_s,
                "max_weight_difference_at_skrebate_size": float(np.max(np.abs(mine - theirs)))})
    return out


def format_result(r: dict[str, Any]) -> str:
    lines = [f"relieff: afford {r['n']} x {r['d']}, k = {r['k']}, {r['jobs']} threads: {r['afford_s']:.2f} s "
             f"(goal {r['goal_s']:.0f} s)"]
    if "skrebate_s" in r:
        lines.append(f"skrebate {r['skrebate_n']} x {r['skrebate_d']}: {r['skrebate_s']:.1f} s, afford on the same "
                     f"{r['afford_s_at_skrebate_size'] * 1e3:.0f} ms ({r['speedup_at_skrebate_size']:.0f}x); weights "
                     f"agree to {r['max_weight_difference_at_skrebate_size']:.1e}")
        lines.append(f"skrebate at full size by n^2 d: {r['skrebate_s_at_full_size'] / 3600:.1f} h, "
                     f"{r['speedup_at_full_size']:.0f}x afford")
    else:
        lines.append(str(r.get("skrebate")))
    return "\n".join(lines)
