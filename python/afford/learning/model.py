"""The learned model of every behaviour's affordance and its file format: each behaviour's
relevant features (ReliefF, tau), their standardisation, its SVM (linear: a weight per feature;
RBF kernel: support vectors and dual coefficients) and the sigmoid that calibrates its decisions,
saved as JSON + npz (no pickle) with a schema version and the feature layout it was learned on.
Beside each behaviour's success, a model may hold a second learned outcome of the same form:
whether the behaviour stays *clean*, touching no object that stays put (``clean``; learned from a
store's ``blocking_contact``)."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import FeatureLayout
from afford._moved import moved
from afford.learning.classifier import AffordanceClassifier
from afford.learning.model_format import check_entry, meta_digest, mirrored, read_model, sha256, stored_as_mirror
from afford.learning.perception import Perception
from afford.perception.feature_layout import layout_json

# One behaviour's model was a BehaviourModel, and KERNELS were named here (one release).
__getattr__ = moved(__name__, {"BehaviourModel": "afford.learning.behaviour_model",
                                "KERNELS": "afford.learning.svm"})

SCHEMA = "afford.affordance-model"
SCHEMA_VERSION = 4
#: Versions this afford reads: 1 lacks the SVM's penalty and C and the calibration; 2 lacks the
#: kernel (every SVM linear).
READS = (1, 2, 3, 4)


class ByBehaviour(list):  # type: ignore[type-arg]
    """AffordanceModel.predict_proba's list of (n, 2) arrays, one per behaviour. Indexed by a
    behaviour's name, that behaviour's P(afforded), and keys, values and items as of a dict of
    them, with a DeprecationWarning: the dict predict_proba returned in afford 0.2."""

    def __init__(self, probabilities: list[npt.NDArray[np.float64]], names: list[str]) -> None:
        super().__init__(probabilities)
        self.names = names

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, str):
            _old_form()
            if key not in self.names:
                raise KeyError(f"no behaviour {key!r}; the model holds {', '.join(self.names)}")
            return super().__getitem__(self.names.index(key))[:, 1]
        return super().__getitem__(key)

    # The dict afford 0.2 returned: its keys, P(afforded) values and items, with the warning.
    def keys(self) -> list[str]:
        _old_form()
        return list(self.names)

    def values(self) -> list[npt.NDArray[np.float64]]:
        _old_form()
        return [p[:, 1] for p in self]

    def items(self) -> list[tuple[str, npt.NDArray[np.float64]]]:
        _old_form()
        return [(n, p[:, 1]) for n, p in zip(self.names, self, strict=True)]


def _old_form() -> None:
    import warnings

    warnings.warn("AffordanceModel.predict_proba(X) indexed by name is afforded_proba(X) now: predict_proba returns "
                  "scikit-learn's list of (n, 2) arrays; the old indexing goes in the next release",
                  DeprecationWarning, stacklevel=3)


class AffordanceModel(Perception):
    """Every behaviour's learned perception (a fitted AffordanceClassifier per behaviour, and per
    behaviour that has one its clean model), and the feature layout it reads.

    Examples
    --------
    >>> import numpy as np
    >>> from afford.learning import AffordanceModel
    >>> model = AffordanceModel.load("complex")               # the shipped model
    >>> list(model.behaviours)[:3]
    ['turn-sharp-left', 'turn-left', 'turn-smooth-left']
    >>> scans = np.zeros((2, model.layout.size), dtype=np.float32)
    >>> [p.shape for p in model.predict_proba(scans)][:2]     # scikit-learn's (n, 2) per behaviour
    [(2, 2), (2, 2)]
    >>> sorted(model.afforded_proba(scans))[0]                # or P(afforded) by name
    'move-forward'
    """

    def __init__(self, behaviours: dict[str, AffordanceClassifier], layout: FeatureLayout | None = None,
                 info: dict[str, Any] | None = None, clean: dict[str, AffordanceClassifier] | None = None) -> None:
        self.behaviours = behaviours
        self.layout = layout if layout is not None else FeatureLayout()
        self.info = info or {}
        # Per behaviour (some or all of them), the learned chance that it touches nothing that
        # stays put: afforded *and* clean is what execution prefers. Empty for a model learned from
        # a store without blocking_contact.
        self.clean: dict[str, AffordanceClassifier] = dict(clean or {})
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

    def predict_proba(self, features: npt.NDArray[Any]) -> ByBehaviour:
        """scikit-learn's probabilities of every behaviour, as a multi-output classifier gives them
        (MultiOutputClassifier): a list of one (n, 2) array per behaviour, in the order of
        ``behaviours``, whose columns are P(not afforded) and P(afforded), for feature vectors
        (n, d) or (d,). Raises as predict, and for a model without calibration.

        Indexing the list by a behaviour's name gives that behaviour's P(afforded), as this method
        did in afford 0.2, with a DeprecationWarning: use afforded_proba for that."""
        F = self._vectors(features)
        return ByBehaviour([m.predict_proba(F) for m in self.behaviours.values()], list(self.behaviours))

    def afforded_proba(self, features: npt.NDArray[Any]) -> dict[str, npt.NDArray[np.float64]]:
        """The calibrated probability that each behaviour is afforded, by name, for feature vectors
        (n, d) or (d,): each an (n,) array. Raises as predict_proba."""
        F = self._vectors(features)
        return {name: m.predict_proba(F)[:, 1] for name, m in self.behaviours.items()}

    def clean_proba(self, features: npt.NDArray[Any]) -> dict[str, npt.NDArray[np.float64]]:
        """The calibrated probability that each behaviour with a clean model touches nothing that
        stays put, for feature vectors (n, d) or (d,). Raises as predict_proba."""
        F = self._vectors(features)
        return {name: m.predict_proba(F)[:, 1] for name, m in self.clean.items()}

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
                meta[section][name] = {"index": k, "tau": m.tau, "intercept": m.intercept_,
                                       "n_relevant": int(m.relevant_.size), "kernel": m.kernel, "penalty": m.penalty,
                                       "C": m.C, "calibration": list(m.calibration_) if m.calibration_ else None,
                                       "cv_curve": m.cv_curve_}
                if stored_as_mirror(m, models):
                    meta[section][name]["mirror_of"] = m.mirror_of_  # loading reads it through the mirror
                    continue
                if m.kernel != "linear":
                    meta[section][name]["gamma"] = m.gamma_
                # The file's arrays, in the order they have always been written (the npz is then
                # byte for byte what an earlier afford wrote).
                arrays.update({f"{prefix}{k}_relevant": m.relevant_, f"{prefix}{k}_mean": m.mean_,
                               f"{prefix}{k}_scale": m.scale_, f"{prefix}{k}_weights": m.feature_importances_})
                if m.kernel == "linear":
                    arrays[f"{prefix}{k}_coef"] = m.coef_
                else:
                    # The support vectors as the features they are (float32, as a store holds them,
                    # which compress well), not standardised: loading standardises them again, bit
                    # for bit what the fit used when it was fitted on float32 features.
                    arrays[f"{prefix}{k}_support"] = (m.support_vectors_ * m.scale_ + m.mean_).astype(np.float32)
                    arrays[f"{prefix}{k}_dual"] = m.dual_coef_
                if m.corrections_ is not None and m.correction_weights_ is not None and len(m.corrections_):
                    meta[section][name]["correction_radius"] = m.correction_radius
                    arrays[f"{prefix}{k}_corrections"] = m.corrections_
                    arrays[f"{prefix}{k}_correction_weights"] = m.correction_weights_
        plain: dict[str, Any] = arrays  # numbers only: load() reads with allow_pickle=False
        np.savez_compressed(out / "model.npz", **plain)
        # The arrays' bytes are covered by model.json, so that no edit of one file passes unseen.
        meta["npz_sha256"] = sha256(out / "model.npz")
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
        meta, version = _read_meta(folder)
        layout = layout if layout is not None else FeatureLayout()
        if meta.get("layout") != layout_json(layout):
            raise ValueError(f"the model was learned on feature layout {meta.get('layout')}, not "
                             f"{layout_json(layout)}: its feature indices would mean other features")
        behaviours, clean = _read_arrays(folder, meta, version, layout)
        unknown = sorted(set(clean) - set(behaviours))
        if unknown:
            raise ValueError(f"{folder / 'model.json'}: 'clean' holds behaviours that 'behaviours' does not: "
                             f"{', '.join(unknown)}")
        return cls(behaviours, layout, meta.get("info", {}), clean)


def _read_meta(folder: Path) -> tuple[dict[str, Any], int]:
    """A model folder's model.json and its schema version, its form checked (its digest, which
    covers the npz too, is checked once the arrays are read)."""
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
            check_entry(folder, section, name, b)
    if not isinstance(meta.get("info", {}), dict):
        raise ValueError(f"{folder / 'model.json'}: expected 'info', an object of how the model was made, got "
                         f"{type(meta['info']).__name__}")
    for part in ("robot", "scanner"):  # what the robot checks compare: an object, or absent
        if part in meta.get("info", {}) and not isinstance(meta["info"][part], dict):
            raise ValueError(f"{folder / 'model.json'}: expected 'info.{part}', an object of the {part}'s fields "
                             f"the model was learned with, got {type(meta['info'][part]).__name__}")
    return meta, version


def _read_arrays(folder: Path, meta: dict[str, Any], version: int, layout: FeatureLayout
                 ) -> tuple[dict[str, AffordanceClassifier], dict[str, AffordanceClassifier]]:
    """Every section's classifiers from model.npz, checked completely, and the digests of both
    files last (arrays of the right form but other values are not the ones saved)."""
    d = layout.size
    try:
        npz = np.load(folder / "model.npz", allow_pickle=False)
    except Exception as e:
        raise ValueError(f"{folder / 'model.npz'} is not a numpy archive of plain arrays: {e}") from e
    try:
        with npz:
            behaviours = {name: read_model(folder, "behaviours", name, b, npz, "b", d, version)
                          for name, b in meta["behaviours"].items() if "mirror_of" not in b}
            clean = {name: read_model(folder, "clean", name, b, npz, "c", d, version)
                     for name, b in meta.get("clean", {}).items() if "mirror_of" not in b}
        behaviours = mirrored(folder, "behaviours", meta["behaviours"], behaviours, layout)
        clean = mirrored(folder, "clean", meta.get("clean", {}), clean, layout)
    except (zipfile.BadZipFile, EOFError, OSError) as e:  # a damaged member (an older file: no digest)
        raise ValueError(f"{folder / 'model.npz'} is damaged: {e}") from None
    # Last, once each array is known to be of its form: arrays of the right form but other
    # values (negated weights, another model's file) are not the ones model.json was saved with.
    digest = meta.get("npz_sha256")
    if version >= 3 and digest != sha256(folder / "model.npz"):
        raise ValueError(f"{folder / 'model.npz'} is not the archive {folder / 'model.json'} was saved with (its "
                         f"SHA-256 differs from npz_sha256 {digest!r}): one of the two was changed or damaged")
    # Last of all, model.json's own content: a number edited in it (a tau, a calibration, the
    # robot it was learned for) has the right form too.
    if version >= 4 and meta.get("json_sha256") != meta_digest(meta):
        raise ValueError(f"{folder / 'model.json'} is not the file that was saved (the SHA-256 of its content "
                         f"differs from its json_sha256 {meta.get('json_sha256')!r}): it was edited or damaged; "
                         "relearn the model or restore the file")
    return behaviours, clean
