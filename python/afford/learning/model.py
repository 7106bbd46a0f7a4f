"""The learned model of every behaviour's affordance and its file format: each behaviour's
relevant features (ReliefF, tau), their standardisation, its SVM (linear: a weight per feature;
RBF kernel: support vectors and dual coefficients) and the sigmoid that calibrates its decisions,
saved as JSON + npz (no pickle) with a schema version and the feature layout it was learned on.
Beside each behaviour's success, a model may hold a second learned outcome of the same form:
whether the behaviour stays *clean*, touching no object that stays put (``clean``; learned from a
store's ``blocking_contact``)."""

from __future__ import annotations

import hashlib
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import FeatureLayout
from afford.learning.classifier import rbf_kernel, sigmoid_probability
from afford.learning.perception import Perception
from afford.perception.feature_layout import layout_json

SCHEMA = "afford.affordance-model"
SCHEMA_VERSION = 4
#: Versions this afford reads: 1 lacks the SVM's penalty and C and the calibration; 2 lacks the
#: kernel (every SVM linear).
READS = (1, 2, 3, 4)
#: The SVM's kernels a model holds.
KERNELS = ("linear", "rbf")


@dataclass
class BehaviourModel:
    """One behaviour's learned perception: which features, and the SVM on them.

    A linear SVM decides by ``z @ coef + intercept`` on the standardised relevant features z; an
    RBF-kernel SVM by ``sum_i dual[i] * exp(-gamma * |z - support[i]|^2) + intercept`` over its
    support vectors (standardised too), and its ``coef`` is empty.
    """

    behaviour: str
    tau: float
    relevant: npt.NDArray[np.int64]        # feature indices (FeatureLayout order), ascending
    mean: npt.NDArray[np.float64]          # standardisation of the relevant features
    scale: npt.NDArray[np.float64]
    coef: npt.NDArray[np.float64]          # linear SVM on the standardised relevant features
    intercept: float
    weights: npt.NDArray[np.float64]       # ReliefF weights of every feature (training split)
    # tau, C, penalty, n_relevant, cv_accuracy of every candidate the cross-validation scored
    cv_curve: list[dict[str, Any]] = field(default_factory=list)
    penalty: str = "l2"                    # the SVM's
    C: float = 1.0
    # Platt's sigmoid of the decision, P(afforded) = 1 / (1 + exp(a f + b)), fitted on held-out
    # folds; None for a model of schema version 1, which predicts but has no probabilities.
    calibration: tuple[float, float] | None = None
    kernel: str = "linear"
    gamma: float | None = None                     # the RBF kernel's, per squared standardised unit
    support: npt.NDArray[np.float64] | None = None  # (m, n_relevant) support vectors, standardised
    dual: npt.NDArray[np.float64] | None = None     # (m,) their dual coefficients (label x alpha)

    # Experience from execution (update): scenes where the behaviour did otherwise than the SVM
    # said, as standardised relevant features (m, n), and each one's weight in the decision.
    corrections: npt.NDArray[np.float64] | None = None
    correction_weights: npt.NDArray[np.float64] | None = None
    # How near (RMS difference per standardised feature) a scene must be to a remembered one for
    # its correction to count fully: chosen between what a re-scan of the same place (other
    # noise) and the same place turned 10 degrees differ by, measured on the move-forward model
    # in the cluttered room, so that a re-scan keeps most of the correction and a turned scene
    # little of it.
    correction_radius: float = 0.45
    # The behaviour whose model this is the mirror image of (Mirror.model), if it is one: the file
    # then stores it as that reference, not as arrays of its own.
    mirror_of: str | None = None
    _support_norms: tuple[Any, npt.NDArray[np.float64]] | None = field(default=None, repr=False, compare=False)

    def _standardised(self, features: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        X = np.atleast_2d(np.asarray(features, dtype=np.float64))[:, self.relevant]
        return np.asarray((X - self.mean) / self.scale)

    def decision(self, features: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        """Signed distance to the SVM's hyperplane (> 0: afforded) for full feature vectors (n, d)
        or (d,), plus the corrections learned in execution near the scenes they came from."""
        X = self._standardised(features)
        f = self._svm(X)
        if self.corrections is not None and self.correction_weights is not None and len(self.corrections):
            d2 = ((X[:, None, :] - self.corrections[None, :, :]) ** 2).sum(axis=2)
            f = f + np.exp(-d2 / (2 * self.correction_radius ** 2 * X.shape[1])) @ self.correction_weights
        return np.asarray(f)

    def _svm(self, X: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The SVM's decision on standardised relevant features (n, n_relevant)."""
        if self.kernel == "linear":
            return np.asarray(X @ self.coef + self.intercept)
        assert self.support is not None and self.dual is not None and self.gamma is not None
        if self._support_norms is None or self._support_norms[0] is not self.support:
            # |support_i|^2, once per support array: a scan's decision then costs one product.
            self._support_norms = (self.support, (self.support * self.support).sum(axis=1))
        return np.asarray(rbf_kernel(X, self.support, self.gamma, self._support_norms[1]) @ self.dual
                          + self.intercept)

    @property
    def n_support(self) -> int:
        """The RBF SVM's support vectors (0 for a linear one)."""
        return 0 if self.support is None else int(self.support.shape[0])

    def update(self, features: npt.NDArray[Any], afforded: bool) -> float:
        """Learns from one experience in execution: the features of the scan a behaviour was chosen
        on, and whether it then succeeded. Where the decision there was not already a margin of 1
        on the right side, a correction centred on this scene is added whose weight brings it to
        exactly that margin; it fades with the distance from the scene (a Gaussian of width
        correction_radius per standardised feature), so that the same mistake in the same place is
        not made again while the answers elsewhere stay what they were. The SVM itself is left as
        it was. Returns the new decision here.
        """
        x = self._standardised(features)
        y = 1.0 if afforded else -1.0
        f = float(self.decision(features)[0])
        if y * f < 1.0 - 1e-9:  # a margin short of 1 (not by rounding alone)
            self.corrections = x if self.corrections is None else np.vstack([self.corrections, x])
            prior = self.correction_weights if self.correction_weights is not None else np.zeros(0)
            self.correction_weights = np.append(prior, y - f)
        return float(self.decision(features)[0])

    def predict(self, features: npt.NDArray[Any]) -> npt.NDArray[np.bool_]:
        return np.asarray(self.decision(features) > 0)

    def probability(self, features: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        """The calibrated probability that the behaviour is afforded.

        Raises
        ------
        ValueError
            For a model without calibration (learned by an afford before schema version 2).
        """
        if self.calibration is None:
            raise ValueError(f"{self.behaviour}: the model holds no calibration (schema version 1): relearn it "
                             "for probabilities")
        return sigmoid_probability(self.decision(features), *self.calibration)

    def curve(self) -> list[dict[str, Any]]:
        """The cross-validated accuracy of the linear SVM against tau (Figures 6.3, 6.4): at the
        chosen penalty and C; for an RBF model, at the penalty and C of the best linear candidate
        (the search scores the linear form over the whole tau grid first)."""
        linear = [c for c in self.cv_curve if c.get("kernel", "linear") == "linear"]
        C, penalty = self.C, self.penalty
        if self.kernel != "linear" and linear:
            best = max(linear, key=lambda c: c["cv_accuracy"])
            C, penalty = best["C"], best.get("penalty", "l2")
        return sorted((c for c in linear if c.get("C", C) == C and c.get("penalty", penalty) == penalty),
                      key=lambda c: c["tau"])


class AffordanceModel(Perception):
    """Every behaviour's learned perception, and the feature layout it reads."""

    def __init__(self, behaviours: dict[str, BehaviourModel], layout: FeatureLayout | None = None,
                 info: dict[str, Any] | None = None, clean: dict[str, BehaviourModel] | None = None) -> None:
        self.behaviours = behaviours
        self.layout = layout if layout is not None else FeatureLayout()
        self.info = info or {}
        # Per behaviour (some or all of them), the learned chance that it touches nothing that
        # stays put: afforded *and* clean is what execution prefers. Empty for a model learned from
        # a store without blocking_contact.
        self.clean: dict[str, BehaviourModel] = dict(clean or {})
        unknown = sorted(set(self.clean) - set(self.behaviours))
        if unknown:
            raise ValueError(f"clean models for behaviours the model does not hold: {', '.join(unknown)}")

    #: The scanner fields that decide what a feature means (its seed and noise do not).
    SCANNER_GEOMETRY = ("alpha_min", "alpha_max", "beta_min", "beta_max", "rows", "cols", "max_range")

    def robot_differences(self, robot: Any) -> list[str] | None:
        """The fields of a RobotDescription in which ``robot`` differs from the robot this model was
        learned with ([] for the same robot; None when the model does not record its robot)."""
        from afford.exploration.provenance import plain

        mine = self.info.get("robot")
        if not isinstance(mine, dict):
            return None
        theirs = plain(robot)
        return sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))

    def scanner_differences(self, config: Any) -> list[str] | None:
        """The geometry fields of a ScannerConfig in which ``config`` differs from the scanner this
        model was learned with ([] for the same; None when the model does not record it)."""
        mine = self.info.get("scanner")
        if not isinstance(mine, dict):
            return None
        return [k for k in self.SCANNER_GEOMETRY if mine.get(k) != getattr(config, k)]

    def check_robot(self, robot: Any, config: Any = None, allow: bool = False) -> list[str]:
        """What differs between this model's robot and scanner and these (a list of "robot.field"
        and "scanner.field"); raises unless ``allow``.

        Raises
        ------
        ValueError
            Naming what differs, when something does and ``allow`` is False.
        """
        differ = [f"robot.{k}" for k in (self.robot_differences(robot) or [])] if robot is not None else []
        if config is not None:
            differ += [f"scanner.{k}" for k in (self.scanner_differences(config) or [])]
        if differ and not allow:
            name = (self.info.get("robot") or {}).get("name", "?")
            raise ValueError(f"the model was learned with another robot or scanner ({name!r}; {', '.join(differ)} "
                             "differ): its features and outcomes would mean other things; pass --any-robot (or "
                             "allow=True) to use it anyway")
        return differ

    def _vectors(self, features: npt.NDArray[Any]) -> npt.NDArray[Any]:
        """Feature vectors (n, d) or (d,) as (n, d), checked: the model's layout size, finite."""
        F = np.atleast_2d(np.asarray(features))
        if F.shape[1] != self.layout.size:
            raise ValueError(f"feature vectors must have {self.layout.size} values (the model's layout), "
                             f"got {F.shape[1]}")
        if not np.isfinite(F).all():
            raise ValueError("feature vectors hold NaN or infinite values")
        return F

    def predict(self, features: npt.NDArray[Any]) -> dict[str, npt.NDArray[np.bool_]]:
        """Afforded or not, per behaviour, for feature vectors (n, d) or (d,).

        Raises
        ------
        ValueError
            When the vectors are not of the model's layout size, or hold NaN.
        """
        F = self._vectors(features)
        return {name: m.predict(F) for name, m in self.behaviours.items()}

    def predict_proba(self, features: npt.NDArray[Any]) -> dict[str, npt.NDArray[np.float64]]:
        """The calibrated probability that each behaviour is afforded, for feature vectors (n, d)
        or (d,). Raises as predict, and for a model without calibration."""
        F = self._vectors(features)
        return {name: m.probability(F) for name, m in self.behaviours.items()}

    def clean_proba(self, features: npt.NDArray[Any]) -> dict[str, npt.NDArray[np.float64]]:
        """The calibrated probability that each behaviour with a clean model touches nothing that
        stays put, for feature vectors (n, d) or (d,). Raises as predict_proba."""
        F = self._vectors(features)
        return {name: m.probability(F) for name, m in self.clean.items()}

    # ------------------------------------------------------------------ files

    def save(self, folder: str | Path) -> Path:
        """Writes model.json and model.npz into folder; returns it."""
        import afford

        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        arrays: dict[str, npt.NDArray[Any]] = {}
        meta: dict[str, Any] = {"schema": SCHEMA, "schema_version": SCHEMA_VERSION,
                                "afford_version": afford.__version__, "layout": layout_json(self.layout),
                                "info": self.info, "behaviours": {}}
        # Each learned outcome's models: success under "behaviours" (arrays b0_..), clean under
        # "clean" (arrays c0_..), only when there are any (a model file without is as before).
        sections = [("behaviours", "b", self.behaviours)] + ([("clean", "c", self.clean)] if self.clean else [])
        for section, prefix, models in sections:
            meta[section] = {}
            for k, (name, m) in enumerate(models.items()):
                meta[section][name] = {"index": k, "tau": m.tau, "intercept": m.intercept,
                                       "n_relevant": int(m.relevant.size), "kernel": m.kernel, "penalty": m.penalty,
                                       "C": m.C, "calibration": list(m.calibration) if m.calibration else None,
                                       "cv_curve": m.cv_curve}
                if _stored_as_mirror(m, models):
                    meta[section][name]["mirror_of"] = m.mirror_of  # loading reads it through the mirror
                    continue
                svm = ("coef",) if m.kernel == "linear" else ("support", "dual")
                if m.kernel != "linear":
                    meta[section][name]["gamma"] = m.gamma
                for key in ("relevant", "mean", "scale", "weights") + svm:
                    arrays[f"{prefix}{k}_{key}"] = getattr(m, key)
                if m.kernel != "linear":
                    # The support vectors as the features they are (float32, as a store holds them,
                    # which compress well), not standardised: loading standardises them again, bit
                    # for bit what the fit used when it was fitted on float32 features.
                    assert m.support is not None
                    arrays[f"{prefix}{k}_support"] = (m.support * m.scale + m.mean).astype(np.float32)
                if m.corrections is not None and m.correction_weights is not None and len(m.corrections):
                    meta[section][name]["correction_radius"] = m.correction_radius
                    arrays[f"{prefix}{k}_corrections"] = m.corrections
                    arrays[f"{prefix}{k}_correction_weights"] = m.correction_weights
        plain: dict[str, Any] = arrays  # numbers only: load() reads with allow_pickle=False
        np.savez_compressed(out / "model.npz", **plain)
        # The arrays' bytes are covered by model.json, so that no edit of one file passes unseen.
        meta["npz_sha256"] = _sha256(out / "model.npz")
        # And model.json's own content (its numbers, its provenance, the npz digest) by json_sha256.
        meta["json_sha256"] = meta_digest(meta)
        (out / "model.json").write_text(json.dumps(meta, indent=1))
        return out

    @staticmethod
    def shipped() -> dict[str, Path]:
        """The models installed with the package, by name: ``complex`` was learned from 2,000 trials
        of the complex environment (Table 6.1), as `afford learn` reports it in the README."""
        root = Path(__file__).resolve().parent.parent / "models"
        return {p.parent.name: p.parent for p in sorted(root.glob("*/model.json"))}

    @classmethod
    def resolve(cls, name: str | Path) -> Path:
        """A model folder: an existing folder (or the folder ``afford learn --out`` wrote, whose
        model/ holds the model), or the name of a shipped model.

        Raises
        ------
        FileNotFoundError
            Naming the shipped models, when ``name`` is neither.
        """
        path = Path(name)
        if path.is_dir():
            if not (path / "model.json").exists() and (path / "model" / "model.json").is_file():
                return path / "model"
            return path
        shipped = cls.shipped()
        if str(name) in shipped:
            return shipped[str(name)]
        raise FileNotFoundError(f"no model '{name}': expected a folder written by AffordanceModel.save or one of "
                                f"the shipped models: {', '.join(shipped) or 'none'}")

    @classmethod
    def load(cls, folder: str | Path, layout: FeatureLayout | None = None) -> AffordanceModel:
        """Reads a saved model and checks it completely.

        Raises
        ------
        FileNotFoundError
            When ``folder`` is neither a folder nor a shipped model's name (see resolve), or lacks
            model.json or model.npz.
        ValueError
            For another schema or version, a layout other than `layout` (default FeatureLayout()),
            or arrays of the wrong shape, type or values.
        """
        folder = cls.resolve(folder)
        for f in ("model.json", "model.npz"):
            if not (folder / f).is_file():
                raise FileNotFoundError(f"no {f} in {folder}: expected a folder written by AffordanceModel.save")
        try:
            meta = json.loads((folder / "model.json").read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ValueError(f"{folder / 'model.json'} is not UTF-8 JSON: {e}") from e
        except RecursionError:
            raise ValueError(f"{folder / 'model.json'} nests deeper than any afford model does: not a model") from None
        if not isinstance(meta, dict) or meta.get("schema") != SCHEMA:
            raise ValueError(f"{folder} does not hold an afford affordance model (schema {SCHEMA!r} expected)")
        version = meta.get("schema_version")
        if not isinstance(version, int) or isinstance(version, bool) or version not in READS:
            plain = isinstance(version, int) and not isinstance(version, bool)
            what = f"{version}" if plain else f"the {type(version).__name__} {version!r}"
            raise ValueError(f"{folder / 'model.json'}: schema_version is {what}; this afford reads the integers "
                             f"{', '.join(map(str, READS[:-1]))} and {READS[-1]}")
        if not isinstance(meta.get("behaviours"), dict) or not meta["behaviours"]:
            raise ValueError(f"{folder / 'model.json'}: expected 'behaviours', an object of one entry per behaviour, "
                             f"got {type(meta['behaviours']).__name__ if 'behaviours' in meta else 'none'}")
        if "clean" in meta and not isinstance(meta["clean"], dict):
            raise ValueError(f"{folder / 'model.json'}: expected 'clean', an object of one entry per behaviour, got "
                             f"{type(meta['clean']).__name__}")
        for section in ("behaviours", "clean"):
            for name, b in meta.get(section, {}).items():
                _check_entry(folder, section, name, b)
        if not isinstance(meta.get("info", {}), dict):
            raise ValueError(f"{folder / 'model.json'}: expected 'info', an object of how the model was made, got "
                             f"{type(meta['info']).__name__}")
        for part in ("robot", "scanner"):  # what the robot checks compare: an object, or absent
            if part in meta.get("info", {}) and not isinstance(meta["info"][part], dict):
                raise ValueError(f"{folder / 'model.json'}: expected 'info.{part}', an object of the {part}'s fields "
                                 f"the model was learned with, got {type(meta['info'][part]).__name__}")
        layout = layout if layout is not None else FeatureLayout()
        if meta.get("layout") != layout_json(layout):
            raise ValueError(f"the model was learned on feature layout {meta.get('layout')}, not "
                             f"{layout_json(layout)}: its feature indices would mean other features")
        d = layout.size
        try:
            npz = np.load(folder / "model.npz", allow_pickle=False)
        except Exception as e:
            raise ValueError(f"{folder / 'model.npz'} is not a numpy archive of plain arrays: {e}") from e
        try:
            with npz:
                behaviours = {name: _read_model(folder, "behaviours", name, b, npz, "b", d, version)
                              for name, b in meta["behaviours"].items() if "mirror_of" not in b}
                clean = {name: _read_model(folder, "clean", name, b, npz, "c", d, version)
                         for name, b in meta.get("clean", {}).items() if "mirror_of" not in b}
            behaviours = _mirrored(folder, "behaviours", meta["behaviours"], behaviours, layout)
            clean = _mirrored(folder, "clean", meta.get("clean", {}), clean, layout)
        except (zipfile.BadZipFile, EOFError, OSError) as e:  # a damaged member (an older file: no digest)
            raise ValueError(f"{folder / 'model.npz'} is damaged: {e}") from None
        # Last, once each array is known to be of its form: arrays of the right form but other
        # values (negated weights, another model's file) are not the ones model.json was saved with.
        digest = meta.get("npz_sha256")
        if version >= 3 and digest != _sha256(folder / "model.npz"):
            raise ValueError(f"{folder / 'model.npz'} is not the archive {folder / 'model.json'} was saved with (its "
                             f"SHA-256 differs from npz_sha256 {digest!r}): one of the two was changed or damaged")
        # Last of all, model.json's own content: a number edited in it (a tau, a calibration, the
        # robot it was learned for) has the right form too.
        if version >= 4 and meta.get("json_sha256") != meta_digest(meta):
            raise ValueError(f"{folder / 'model.json'} is not the file that was saved (the SHA-256 of its content "
                             f"differs from its json_sha256 {meta.get('json_sha256')!r}): it was edited or damaged; "
                             "relearn the model or restore the file")
        unknown = sorted(set(clean) - set(behaviours))
        if unknown:
            raise ValueError(f"{folder / 'model.json'}: 'clean' holds behaviours that 'behaviours' does not: "
                             f"{', '.join(unknown)}")
        return cls(behaviours, layout, meta.get("info", {}), clean)


def meta_digest(meta: dict[str, Any]) -> str:
    """The SHA-256 of a model.json's content but its json_sha256: its canonical JSON (sorted keys,
    no spaces), which a file written with other whitespace or key order gives too."""
    body = {k: v for k, v in meta.items() if k != "json_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":")).encode("utf-8")).hexdigest()


def _stored_as_mirror(m: BehaviourModel, models: dict[str, BehaviourModel]) -> bool:
    """Whether ``m`` is saved as a reference to the model it mirrors: that model is saved beside it,
    is no mirror image itself, and neither has corrections of its own (Mirror.model carries none)."""
    leader = models.get(m.mirror_of) if m.mirror_of is not None else None
    return (leader is not None and leader.mirror_of is None and m.corrections is None
            and leader.corrections is None)


def _mirrored(folder: Path, section: str, entries: dict[str, Any], read: dict[str, BehaviourModel],
              layout: FeatureLayout) -> dict[str, BehaviourModel]:
    """A section's models in the file's order, each entry with ``mirror_of`` made the mirror image
    of the model it names (checked against the entry's tau, relevant count and intercept)."""
    from afford.learning.symmetry import Mirror

    out: dict[str, BehaviourModel] = {}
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
        if (m.tau, m.relevant.size, m.intercept) != (b["tau"], b["n_relevant"], b["intercept"]):
            raise ValueError(f"{folder / 'model.json'}: {section} {name!r} does not match the mirror image of "
                             f"{leader!r} (tau, n_relevant and intercept differ)")
        m.cv_curve = list(b.get("cv_curve", m.cv_curve))
        out[name] = m
    return out


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _check_entry(folder: Path, section: str, name: str, b: Any) -> None:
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


def _read_model(folder: Path, section: str, name: str, b: dict[str, Any], npz: Any, prefix: str, d: int,
                version: int) -> BehaviourModel:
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
    m = BehaviourModel(
        behaviour=name, tau=float(b["tau"]), relevant=rel.astype(np.int64),
        mean=arr["mean"].astype(np.float64), scale=arr["scale"].astype(np.float64),
        coef=arr["coef"].astype(np.float64) if kernel == "linear" else np.zeros(0), intercept=float(b["intercept"]),
        weights=arr["weights"].astype(np.float64), cv_curve=list(b.get("cv_curve", [])),
        penalty=str(penalty), C=float(C),
        calibration=(float(calibration[0]), float(calibration[1])) if calibration else None, kernel=str(kernel))
    if kernel != "linear":
        m.gamma = float(b["gamma"])  # checked above: a positive finite number
        m.support = (arr["support"].astype(np.float64) - m.mean) / m.scale  # saved as features: standardised
        m.dual = arr["dual"].astype(np.float64)
    if f"{prefix}{k}_corrections" in npz:  # experience from execution (BehaviourModel.update)
        corr, cw = npz[f"{prefix}{k}_corrections"], npz.get(f"{prefix}{k}_correction_weights")
        radius = b.get("correction_radius")
        if (cw is None or corr.ndim != 2 or corr.shape != (cw.size, n) or not np.isfinite(corr).all()
                or not np.isfinite(cw).all() or not isinstance(radius, (int, float)) or not radius > 0):
            raise ValueError(f"{what} in {folder}: expected corrections ({n} standardised "
                             "features each), one finite weight per correction and a positive "
                             "correction_radius")
        m.corrections, m.correction_weights = corr.astype(np.float64), cw.astype(np.float64)
        m.correction_radius = float(radius)
    return m
