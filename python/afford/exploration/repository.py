"""The exploration repository: a Zarr store of trials, written by one writer, crash-safe.

Layout (a Zarr v3 group; trial i is row i of every array, chunked ``chunk`` rows at a time):

======================  ==================  ==============================================
array                   shape, dtype        what
======================  ==================  ==============================================
``features``            (n, 35100) f4       the range-image features (FeatureLayout order)
``success``             (n, b) bool         per behaviour (``behaviours`` attribute order)
``longitudinal``        (n, b) f4           m, start frame
``lateral``             (n, b) f4           m, left positive
``heading_change``      (n, b) f4           rad
``touched``             (n, b) i2           objects the robot touched
``simulated_steps``     (n, b) i2           control steps simulated (shortcuts simulate fewer)
``seeds``               (n,) i8             the trial's seed (environment and scanner noise)
``environments``        (n,) str            the trial's world, afford XML, every number exact
``categories``          (n,) str            the objects' categories, comma-separated
``range_images``        (n, 360, 360) f4    optional: the downscaled ranges the features see
======================  ==================  ==============================================

The features are float32 because that is what they are: ranges in float32 metres and histogram
fractions k/n computed in float32; any narrower type would change them. zstd compresses them (most
histogram bins are 0).

Crash safety: a chunk of rows is written once, whole, and only then committed by appending its
index to ``commits.log`` (flushed and fsynced). Readers see only committed rows; a chunk that was
being written when the writer died is not committed and is rewritten whole on resume, so no write
ever touches a committed chunk.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from afford._core import PhysicsConfig, RobotDescription, ScannerConfig
from afford.exploration.trial import TrialConfig, TrialResult
from afford.feature_layout import layout_json

SCHEMA = "afford.exploration"
SCHEMA_VERSION = 1
COMMIT_LOG = "commits.log"
_PER_BEHAVIOUR = {"success": "bool", "longitudinal": "float32", "lateral": "float32", "heading_change": "float32",
                  "touched": "int16", "simulated_steps": "int16"}


def _plain(obj: Any) -> Any:
    """A core config object's readable fields as JSON-able data (for provenance)."""
    if isinstance(obj, (bool, int, float, str)) or obj is None:
        return obj
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    out = {}
    for name in dir(obj):
        if name.startswith("_"):
            continue
        value = getattr(obj, name)
        if callable(value):
            continue
        out[name] = _plain(value)
    return out


def provenance(config: TrialConfig, robot: RobotDescription) -> dict[str, Any]:
    """Everything a trial's data depends on, besides its seed."""
    import afford

    return {
        "afford_version": afford.__version__,
        "trial_config": config.to_json(),
        "robot": _plain(robot),
        "physics": _plain(PhysicsConfig()),
        "scanner": _plain(ScannerConfig()),
        "feature_layout": layout_json(),
        "behaviours": [{"name": b.name, "v_left": b.v_left, "v_right": b.v_right, "steps": b.steps}
                       for b in config.tried()],
    }


class Repository:
    """An exploration store on disk. Open it with :meth:`create`, :meth:`open` or :meth:`resume`."""

    def __init__(self, path: Path, group: Any) -> None:
        self.path = path
        self._group = group

    # ------------------------------------------------------------------ opening

    @classmethod
    def create(cls, path: str | Path, config: TrialConfig, n_trials: int, run_seed: int,
               robot: RobotDescription | None = None, chunk: int = 16) -> Repository:
        """A new, empty store for n_trials trials.

        Raises
        ------
        FileExistsError
            When something already exists at path (a store is never silently overwritten).
        ValueError
            For n_trials or chunk < 1.
        """
        import zarr
        from zarr.codecs import ZstdCodec

        path = Path(path)
        if n_trials < 1 or chunk < 1:
            raise ValueError(f"n_trials and chunk must be >= 1, got {n_trials} and {chunk}")
        if path.exists():
            raise FileExistsError(f"{path} already exists: resume it, or choose another path")
        robot = robot if robot is not None else RobotDescription.kurt3d()
        group = zarr.open_group(str(path), mode="w-")
        meta = {"schema": SCHEMA, "schema_version": SCHEMA_VERSION, "n_trials": n_trials, "run_seed": run_seed,
                "chunk": chunk, **provenance(config, robot)}
        group.attrs.update(meta)
        zstd = ZstdCodec(level=3)
        n_b = len(meta["behaviours"])
        size = meta["feature_layout"]["size"]
        group.create_array("features", shape=(n_trials, size), chunks=(chunk, size), dtype="float32",
                           compressors=zstd, fill_value=np.nan)
        for name, dtype in _PER_BEHAVIOUR.items():
            group.create_array(name, shape=(n_trials, n_b), chunks=(chunk, n_b), dtype=dtype, compressors=zstd)
        group.create_array("seeds", shape=(n_trials,), chunks=(chunk,), dtype="int64", compressors=zstd)
        group.create_array("environments", shape=(n_trials,), chunks=(chunk,), dtype=str)
        group.create_array("categories", shape=(n_trials,), chunks=(chunk,), dtype=str)
        if config.save_range_images:
            layout = meta["feature_layout"]
            h, w = layout["grid_rows"] * layout["pixels_per_grid"], layout["grid_cols"] * layout["pixels_per_grid"]
            group.create_array("range_images", shape=(n_trials, h, w), chunks=(chunk, h, w), dtype="float32",
                               compressors=zstd, fill_value=np.nan)
        (path / COMMIT_LOG).touch()
        return cls(path, group)

    @classmethod
    def open(cls, path: str | Path, mode: Literal["r", "r+"] = "r") -> Repository:
        """An existing store, checked to be one of afford's exploration stores of this schema.

        Raises
        ------
        FileNotFoundError
            When nothing is at path.
        ValueError
            When it is not an afford exploration store, or of another schema version.
        """
        import zarr

        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"no exploration store at {path}")
        try:
            group = zarr.open_group(str(path), mode=mode)
        except Exception as e:  # zarr raises several types for a folder that is not a group
            raise ValueError(f"{path} is not a Zarr store: {e}") from e
        attrs = dict(group.attrs)
        if attrs.get("schema") != SCHEMA:
            raise ValueError(f"{path} is not an afford exploration store (schema {attrs.get('schema')!r}, "
                             f"expected {SCHEMA!r})")
        if attrs.get("schema_version") != SCHEMA_VERSION:
            raise ValueError(f"{path} has schema version {attrs.get('schema_version')}, this afford reads "
                             f"version {SCHEMA_VERSION}")
        if not (path / COMMIT_LOG).is_file():
            raise ValueError(f"{path} has no {COMMIT_LOG}: not an afford exploration store, or damaged")
        return cls(path, group)

    @classmethod
    def resume(cls, path: str | Path, config: TrialConfig, n_trials: int, run_seed: int,
               robot: RobotDescription | None = None, chunk: int = 16) -> Repository:
        """The store at path if it exists (checked to hold this very run), else a new one.

        Raises
        ------
        ValueError
            When the existing store was made with another configuration, seed, robot, chunk size,
            trial count or afford version, naming what differs.
        """
        path = Path(path)
        if not path.exists():
            return cls.create(path, config, n_trials, run_seed, robot, chunk)
        repo = cls.open(path, mode="r+")
        have = dict(repo._group.attrs)
        differ = [k for k, v in {"n_trials": n_trials, "chunk": chunk}.items() if have.get(k) != v]
        differ += repo.differences(config, run_seed, robot)
        if differ:
            raise ValueError(f"{path} holds a run of another configuration ({', '.join(differ)} differ): resume it "
                             f"with the same arguments, or write to another path")
        return repo

    def differences(self, config: TrialConfig, run_seed: int, robot: RobotDescription | None = None,
                    behaviours: bool = True) -> list[str]:
        """The provenance entries in which this store's trials differ from those a run of
        ``config``, ``run_seed`` and ``robot`` would make: [] when every trial is that run's trial.
        With ``behaviours=False``, which behaviours the trials try does not count (each behaviour
        starts from the same reset world, so a behaviour tried in both gives the same outcome)."""
        robot = robot if robot is not None else RobotDescription.kurt3d()
        want = {"run_seed": run_seed, **provenance(config, robot)}
        have = dict(self._group.attrs)
        if not behaviours:
            want.pop("behaviours")
            want["trial_config"] = {k: v for k, v in want["trial_config"].items() if k != "behaviours"}
            have["trial_config"] = {k: v for k, v in (have.get("trial_config") or {}).items() if k != "behaviours"}
        return [k for k, v in want.items() if json.dumps(have.get(k), sort_keys=True) != json.dumps(v, sort_keys=True)]

    # ------------------------------------------------------------------ writing

    @property
    def attrs(self) -> dict[str, Any]:
        return dict(self._group.attrs)

    @property
    def n_trials(self) -> int:
        return int(self._group.attrs["n_trials"])

    @property
    def chunk(self) -> int:
        return int(self._group.attrs["chunk"])

    @property
    def behaviour_names(self) -> list[str]:
        return [b["name"] for b in self._group.attrs["behaviours"]]

    def chunk_rows(self, c: int) -> range:
        return range(c * self.chunk, min(self.n_trials, (c + 1) * self.chunk))

    def n_chunks(self) -> int:
        return -(-self.n_trials // self.chunk)

    def committed_chunks(self) -> set[int]:
        """Chunks named by complete lines of the commit log (a torn last line is not a commit)."""
        text = (self.path / COMMIT_LOG).read_text()
        lines = text.split("\n")
        complete = lines[:-1]  # the part after the last newline is torn or empty
        out = set()
        for line in complete:
            line = line.strip()
            if line:
                out.add(int(line))
        return out

    def write_chunk(self, c: int, results: Sequence[TrialResult], crash_after: str | None = None) -> None:
        """Writes every row of chunk c, then commits it. `crash_after` names an array after which the
        process kills itself (SIGKILL, its whole process group): the crash tests' hook.

        Raises
        ------
        ValueError
            When the results are not exactly the chunk's rows, or the chunk is committed already.
        """
        rows = self.chunk_rows(c)
        if sorted(r.index for r in results) != list(rows):
            raise ValueError(f"chunk {c} holds rows {rows.start}..{rows.stop - 1}, got trials "
                             f"{sorted(r.index for r in results)}")
        if c in self.committed_chunks():
            raise ValueError(f"chunk {c} is committed already; committed chunks are never rewritten")
        ordered = sorted(results, key=lambda r: r.index)
        sl = slice(rows.start, rows.stop)
        g = self._group

        def put(name: str, data: Any) -> None:
            g[name][sl] = data
            if crash_after == name:
                import signal

                os.killpg(os.getpgid(0), signal.SIGKILL)

        put("features", np.stack([r.features for r in ordered]))
        for name in _PER_BEHAVIOUR:
            put(name, np.stack([getattr(r, name) for r in ordered]))
        put("seeds", np.array([r.seed for r in ordered], dtype=np.int64))
        put("environments", np.array([r.environment_xml for r in ordered], dtype=object))
        put("categories", np.array([",".join(r.categories) for r in ordered], dtype=object))
        if "range_images" in g:
            images = [r.range_image for r in ordered]
            if any(i is None for i in images):
                raise ValueError("this store keeps range images, but a trial came without one")
            put("range_images", np.stack([i for i in images if i is not None]))
        with open(self.path / COMMIT_LOG, "a") as log:
            log.write(f"{c}\n")
            log.flush()
            os.fsync(log.fileno())

    # ------------------------------------------------------------------ reading

    def committed(self) -> npt.NDArray[np.int64]:
        """Indices of the committed trials, ascending."""
        rows: list[int] = []
        for c in sorted(self.committed_chunks()):
            rows.extend(self.chunk_rows(c))
        return np.asarray(rows, dtype=np.int64)

    def __len__(self) -> int:
        return len(self.committed())

    def features(self) -> Any:
        """The features array, lazily (a Zarr array: index it to read rows); only committed rows are
        meaningful (uncommitted rows read as NaN)."""
        return self._group["features"]

    def array(self, name: str) -> Any:
        """Any array of the layout above, lazily."""
        if name not in self._group:
            raise KeyError(f"no array {name!r} in {self.path}; it holds {sorted(self._group.array_keys())}")
        return self._group[name]

    def behaviour_index(self, behaviour: str) -> int:
        names = self.behaviour_names
        if behaviour not in names:
            raise KeyError(f"no behaviour {behaviour!r}: the store holds {', '.join(names)}")
        return names.index(behaviour)

    def dataset(self, behaviour: str, trials: Iterable[int] | None = None
                ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.bool_]]:
        """(X, y) for one behaviour: the features and successes of the given committed trials (all
        committed ones by default), read in chunk-sized blocks. Raises as :meth:`datasets` does."""
        X, ys = self.datasets([behaviour], trials)
        return X, ys[behaviour]

    def datasets(self, behaviours: Iterable[str] | None = None, trials: Iterable[int] | None = None
                 ) -> tuple[npt.NDArray[np.float32], dict[str, npt.NDArray[np.bool_]]]:
        """The features of the given committed trials, read once, and each behaviour's successes on
        them (every behaviour of the store by default), in the order asked for.

        Raises
        ------
        KeyError
            When the store holds no such behaviour.
        ValueError
            When a trial asked for is not committed.
        """
        names = list(behaviours) if behaviours is not None else self.behaviour_names
        columns = [self.behaviour_index(b) for b in names]
        idx = self.committed() if trials is None else np.asarray(list(trials), dtype=np.int64)
        missing = np.setdiff1d(idx, self.committed())
        if missing.size:
            raise ValueError(f"trials {missing[:5].tolist()} are not committed in {self.path}")
        features, success = self._group["features"], self._group["success"]
        order = np.argsort(idx, kind="stable")
        X = np.empty((len(idx), features.shape[1]), dtype=np.float32)
        Y = np.empty((len(idx), success.shape[1]), dtype=bool)
        sorted_idx = idx[order]
        for start in range(0, len(sorted_idx), 256):
            block = sorted_idx[start:start + 256]
            X[order[start:start + 256]] = features.get_orthogonal_selection((block, slice(None)))
            Y[order[start:start + 256]] = success.get_orthogonal_selection((block, slice(None)))
        return X, {name: np.ascontiguousarray(Y[:, c]) for name, c in zip(names, columns, strict=True)}

    def split(self, n_train: int, n_test: int | None = None, seed: int = 0
              ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Disjoint train and test trial indices drawn from the committed trials (the thesis: 2,000
        and 1,000 of 3,000): a trial is one sample of every behaviour, so no trial is ever in both.

        Raises
        ------
        ValueError
            When fewer trials are committed than asked for.
        """
        trials = self.committed()
        n_test = len(trials) - n_train if n_test is None else n_test
        if n_train < 1 or n_test < 0 or n_train + n_test > len(trials):
            raise ValueError(f"cannot split {len(trials)} committed trials into {n_train} for training and "
                             f"{n_test} for testing")
        perm = np.random.default_rng(seed).permutation(trials)
        return np.sort(perm[:n_train]), np.sort(perm[n_train:n_train + n_test])
