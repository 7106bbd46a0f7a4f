"""Reading a model file's parts (docs/model-format.md): each behaviour's entry checked and read
from model.json and model.npz, mirror images rebuilt from their twins, and the digests that cover
both files."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np

from afford._core import FeatureLayout
from afford.learning.classifier import AffordanceClassifier
from afford.learning.svm import KERNELS


def meta_digest(meta: dict[str, Any]) -> str:
    """The SHA-256 of a model.json's content but its json_sha256: its canonical JSON (sorted keys,
    no spaces), which a file written with other whitespace or key order gives too."""
    body = {k: v for k, v in meta.items() if k != "json_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":")).encode("utf-8")).hexdigest()


def stored_as_mirror(m: AffordanceClassifier, models: dict[str, AffordanceClassifier]) -> bool:
    """Whether ``m`` is saved as a reference to the model it mirrors: that model is saved beside it,
    is no mirror image itself, and neither has corrections of its own (Mirror.model carries none)."""
    leader = models.get(m.mirror_of_) if m.mirror_of_ is not None else None
    return (leader is not None and leader.mirror_of_ is None and m.corrections_ is None
            and leader.corrections_ is None)


def mirrored(folder: Path, section: str, entries: dict[str, Any], read: dict[str, AffordanceClassifier],
              layout: FeatureLayout) -> dict[str, AffordanceClassifier]:
    """A section's models in the file's order, each entry with ``mirror_of`` made the mirror image
    of the model it names (checked against the entry's tau, relevant count and intercept)."""
    from afford.learning.symmetry import Mirror

    out: dict[str, AffordanceClassifier] = {}
    permutation = np.asarray(layout.mirror_permutation(), dtype=np.int64)
    for name, b in entries.items():
        leader = b.get("mirror_of")
        if leader is None:
            out[name] = read[name]
            continue
        if leader not in read:
            raise ValueError(f"{folder / 'model.json'}: {section} {name!r} is the mirror image of {leader!r}, which "
                             f"the file does not hold with arrays of its own")
        m = Mirror(permutation, {leader: name}).model(read[leader])
        if (m.tau, m.relevant_.size, m.intercept_) != (b["tau"], b["n_relevant"], b["intercept"]):
            raise ValueError(f"{folder / 'model.json'}: {section} {name!r} does not match the mirror image of "
                             f"{leader!r} (tau, n_relevant and intercept differ)")
        m.cv_curve_ = list(b.get("cv_curve", m.cv_curve_))
        out[name] = m
    return out


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def check_entry(folder: Path, section: str, name: str, b: Any) -> None:
    """A model.json entry of one behaviour has its numbers (index and n_relevant integers)."""
    fields = {"index": int, "n_relevant": int, "tau": float, "intercept": float}
    bad = [k for k, kind in fields.items()
           if not isinstance(b, dict) or isinstance(b.get(k), bool)
           or not isinstance(b.get(k), (int, float) if kind is float else int)]
    if bad:
        where = "behaviour" if section == "behaviours" else "clean model of"
        raise ValueError(f"{folder / 'model.json'}: {where} {name!r} needs {', '.join(bad)} as "
                         f"{'numbers' if len(bad) > 1 else 'a number'} (index and n_relevant integers), got "
                         + ", ".join(f"{k} {b.get(k)!r}" if isinstance(b, dict) else repr(b) for k in bad))


def read_model(folder: Path, section: str, name: str, b: dict[str, Any], npz: Any, prefix: str, d: int,
                version: int) -> AffordanceClassifier:
    """One behaviour's model of a section ("behaviours": success, arrays b<k>_..; "clean", arrays
    c<k>_..) from model.json's entry and model.npz, checked completely."""
    what = f"behaviour {name!r}" if section == "behaviours" else f"the clean model of {name!r}"
    k = b["index"]
    kernel = b.get("kernel", "linear")
    if version >= 3 and kernel not in KERNELS:
        raise ValueError(f"{what} in {folder / 'model.json'}: expected kernel one of {', '.join(KERNELS)}, got "
                         f"{kernel!r}")
    svm = ("coef",) if kernel == "linear" else ("support", "dual")
    try:
        arr = {key: npz[f"{prefix}{k}_{key}"] for key in ("relevant", "mean", "scale", "weights") + svm}
    except KeyError as e:
        raise ValueError(f"model.npz lacks {e} for {what}") from e
    except ValueError as e:  # an object array: it would need pickle
        raise ValueError(f"{folder / 'model.npz'} is not a numpy archive of plain arrays ({what}: {e})") from e
    rel = arr["relevant"]
    n = rel.size
    ok = (rel.dtype.kind in "iu" and rel.ndim == 1 and n >= 1 and rel.min() >= 0 and rel.max() < d
          and np.all(np.diff(rel) > 0) and n == b["n_relevant"]
          and all(arr[key].shape == (n,) for key in ("mean", "scale"))
          and arr["weights"].shape == (d,)
          and all(np.isfinite(arr[key]).all() for key in ("mean", "scale", "weights") + svm)
          and np.all(arr["scale"] > 0) and np.isfinite(b["intercept"]) and np.isfinite(b["tau"]))
    if not ok:
        raise ValueError(f"{what} in {folder}: the arrays do not form a model of {n} relevant "
                         f"features of {d} (indices ascending in range, finite values, positive scales)")
    gamma = b.get("gamma")
    if kernel == "linear" and arr["coef"].shape != (n,):
        raise ValueError(f"{what} in {folder}: a linear SVM needs one coefficient per relevant feature ({n}), "
                         f"got coef of shape {arr['coef'].shape}")
    if kernel != "linear":
        S, dual = arr["support"], arr["dual"]
        if not (S.ndim == 2 and S.shape[0] >= 1 and S.shape[1] == n and dual.shape == (S.shape[0],)
                and isinstance(gamma, (int, float)) and not isinstance(gamma, bool) and np.isfinite(gamma)
                and gamma > 0):
            raise ValueError(f"{what} in {folder}: an RBF SVM needs support vectors (m, {n}), m dual coefficients "
                             f"and a positive finite gamma; got support {S.shape}, dual {dual.shape}, gamma "
                             f"{gamma!r}")
    penalty, C, calibration = b.get("penalty", "l2"), b.get("C", 1.0), b.get("calibration")
    if version >= 2 and not (penalty in ("l1", "l2") and isinstance(C, (int, float)) and np.isfinite(C)
                             and C > 0 and isinstance(calibration, list) and len(calibration) == 2
                             and all(isinstance(v, (int, float)) and np.isfinite(v) for v in calibration)):
        raise ValueError(f"{what} in {folder / 'model.json'}: expected penalty 'l1' or 'l2', "
                         f"a positive C and calibration [a, b] of two finite numbers, got penalty "
                         f"{penalty!r}, C {C!r}, calibration {calibration!r}")
    params: dict[str, Any] = {"behaviour": name, "tau": float(b["tau"]), "penalty": str(penalty), "C": float(C),
                              "kernel": str(kernel)}
    mean, scale = arr["mean"].astype(np.float64), arr["scale"].astype(np.float64)
    state: dict[str, Any] = dict(
        relevant_=rel.astype(np.int64), mean_=mean, scale_=scale,
        coef_=arr["coef"].astype(np.float64) if kernel == "linear" else np.zeros(0), intercept_=float(b["intercept"]),
        feature_importances_=arr["weights"].astype(np.float64), cv_curve_=list(b.get("cv_curve", [])),
        calibration_=(float(calibration[0]), float(calibration[1])) if calibration else None)
    if kernel != "linear":
        params["gamma_scale"] = float(b["gamma"]) * n  # checked above: a positive finite number
        state.update(gamma_=float(b["gamma"]), dual_coef_=arr["dual"].astype(np.float64),
                     support_vectors_=(arr["support"].astype(np.float64) - mean) / scale)  # saved as features
    if f"{prefix}{k}_corrections" in npz:  # experience from execution (AffordanceClassifier.update)
        corr, cw = npz[f"{prefix}{k}_corrections"], npz.get(f"{prefix}{k}_correction_weights")
        radius = b.get("correction_radius")
        if (cw is None or corr.ndim != 2 or corr.shape != (cw.size, n) or not np.isfinite(corr).all()
                or not np.isfinite(cw).all() or not isinstance(radius, (int, float)) or not radius > 0):
            raise ValueError(f"{what} in {folder}: expected corrections ({n} standardised "
                             "features each), one finite weight per correction and a positive "
                             "correction_radius")
        state.update(corrections_=corr.astype(np.float64), correction_weights_=cw.astype(np.float64))
        params["correction_radius"] = float(radius)
    return AffordanceClassifier.fitted_from(params, **state)
