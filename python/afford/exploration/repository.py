"""The exploration repository: a Zarr store of trials, written by one writer, crash-safe, checked.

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
``blocking_contact``    (n, b) bool         a touched object stayed put (moved < STAYED_PUT m)
``simulated_steps``     (n, b) i2           control steps simulated (shortcuts simulate fewer)
``remaining_reach``     (n, b) f4           m the outcome could still differ from the full run's
``remaining_turn``      (n, b) f4           rad, likewise (0 and 0: simulated to the end)
``seeds``               (n,) i8             the trial's seed (environment and scanner noise)
``environments``        (n,) str            the trial's world, afford XML, every number exact
``categories``          (n,) str            the objects' categories, comma-separated
``range_images``        (n, 360, 360) f4    optional: the downscaled ranges the features see
======================  ==================  ==============================================

The features are float32 because that is what they are: ranges in float32 metres and histogram
fractions k/n computed in float32; any narrower type would change them. zstd compresses them (most
histogram bins are 0).

Integrity (afford.exploration.commit_log, afford.exploration.chunks). A chunk of rows is written
once, whole; its files are fsynced; only then is it committed by one line of ``commits.log`` with a
digest of every array's values on its rows. So a kill at any moment leaves every committed chunk
whole (a chunk being written is rewritten on resume; a torn commit line is discarded), and a damaged
store is never read as valid: every chunk read is checked against its digest, once per open.
:meth:`Repository.verify` (``afford verify STORE``) checks a whole store, and
:meth:`Repository.repair` (``afford explore ... --repair``) drops the damaged chunks' commits so
that the run computes them again, equal bit for bit to a clean run's (a trial is a pure function of
its index and the run's seed). Its provenance (afford.exploration.provenance) has a digest too.

A store can be extended: a run of more trials with the same configuration and seed keeps the
committed trials and adds the rest (a partly filled last chunk is computed again, whole).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from afford._core import FeatureLayout, RobotDescription
from afford.exploration.chunks import ChunkReader
from afford.exploration.commit_log import (
    COMMIT_LOG,
    WRITER_LOCK,
    Commit,
    CommitLog,
    StoreDamageError,
    StoreLockedError,
    digest,
    fsync,
    writer_lock,
)
from afford.exploration.integrity import Verification, check_attrs, repair, verify
from afford.exploration.provenance import PROVENANCE, plain, provenance, provenance_digest, robot_from_plain
from afford.exploration.store_layout import (
    ARRAYS,
    MAX_CHUNK,
    MAX_TRIALS,
    PER_BEHAVIOUR,
    SCHEMA,
    SCHEMA_VERSION,
    check_size,
)
from afford.exploration.trial import TrialConfig, TrialResult

# Kept importable from here, where they were: the store's names for its log, lock and provenance.
__all__ = ["COMMIT_LOG", "MAX_CHUNK", "MAX_TRIALS", "PROVENANCE", "SCHEMA", "SCHEMA_VERSION", "WRITER_LOCK", "Commit",
           "Repository", "StoreDamageError", "StoreLockedError", "Verification", "check_size", "digest", "plain",
           "provenance", "provenance_digest", "robot_from_plain", "writer_lock"]

class Repository:
    """An exploration store on disk. Open it with :meth:`create`, :meth:`open` or :meth:`resume`."""

    def __init__(self, path: Path, group: Any) -> None:
        self.path = path
        self._group = group
        # The attributes and arrays, read once (Zarr reads zarr.json from disk on every access).
        self._attrs: dict[str, Any] = dict(group.attrs)
        self._arrays = sorted(name for name in ARRAYS if name in group)
        self.log = CommitLog(path, self)  # its lines checked against this store's chunks and arrays
        self.chunks = ChunkReader(path, group, self.chunk)  # committed chunks' values, checked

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
            For n_trials or chunk outside 1 .. MAX_TRIALS and 1 .. MAX_CHUNK.
        """
        import zarr
        from zarr.codecs import ZstdCodec

        path = Path(path)
        check_size(n_trials, chunk)
        if path.exists():
            raise FileExistsError(f"{path} already exists: resume it, or choose another path")
        robot = robot if robot is not None else RobotDescription.kurt3d()
        group = zarr.open_group(str(path), mode="w-")
        meta = {"schema": SCHEMA, "schema_version": SCHEMA_VERSION, "n_trials": n_trials, "run_seed": run_seed,
                "chunk": chunk, **provenance(config, robot)}
        meta["provenance_digest"] = provenance_digest(meta)
        group.attrs.update(meta)
        zstd = ZstdCodec(level=3)
        n_b = len(meta["behaviours"])
        size = meta["feature_layout"]["size"]
        group.create_array("features", shape=(n_trials, size), chunks=(chunk, size), dtype="float32",
                           compressors=zstd, fill_value=np.nan)
        for name, dtype in PER_BEHAVIOUR.items():
            group.create_array(name, shape=(n_trials, n_b), chunks=(chunk, n_b), dtype=dtype, compressors=zstd)
        group.create_array("seeds", shape=(n_trials,), chunks=(chunk,), dtype="int64", compressors=zstd)
        group.create_array("environments", shape=(n_trials,), chunks=(chunk,), dtype=str)
        group.create_array("categories", shape=(n_trials,), chunks=(chunk,), dtype=str)
        if config.save_range_images:
            h, w = FeatureLayout().image_rows, FeatureLayout().image_cols  # the layout layout_json() records
            group.create_array("range_images", shape=(n_trials, h, w), chunks=(chunk, h, w), dtype="float32",
                               compressors=zstd, fill_value=np.nan)
        (path / COMMIT_LOG).touch()
        return cls(path, group)

    @classmethod
    def open(cls, path: str | Path, mode: Literal["r", "r+"] = "r") -> Repository:
        """An existing store, checked to be one of afford's exploration stores of a schema this
        afford reads (2; and 1, without digests, for reading only).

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
        check_attrs(path, dict(group.attrs), mode)
        return cls(path, group)

    @classmethod
    def resume(cls, path: str | Path, config: TrialConfig, n_trials: int, run_seed: int,
               robot: RobotDescription | None = None, chunk: int = 16) -> Repository:
        """The store at path if it exists (checked to hold this very run, and extended when asked
        for more trials than it holds), else a new one. A torn last commit line is discarded.

        Raises
        ------
        ValueError
            When the existing store was made with another configuration, seed, robot, chunk size or
            afford version, naming what differs, or holds more trials than asked for.
        StoreDamageError
            When its commit log is damaged beyond a torn last line.
        """
        path = Path(path)
        check_size(n_trials, chunk)
        if not path.exists():
            return cls.create(path, config, n_trials, run_seed, robot, chunk)
        repo = cls.open(path, mode="r+")
        have = dict(repo._group.attrs)
        differ = ["chunk"] if have.get("chunk") != chunk else []
        differ += repo.differences(config, run_seed, robot)
        if differ:
            raise ValueError(f"{path} holds a run of another configuration ({', '.join(differ)} differ): resume it "
                             f"with the same arguments, or write to another path")
        if n_trials < repo.n_trials:
            raise ValueError(f"{path} holds a run of {repo.n_trials:,} trials, more than the {n_trials:,} asked for: "
                             f"ask for at least {repo.n_trials:,} (its first {n_trials:,} trials are the run's first "
                             f"{n_trials:,}; learn from them with afford learn --train/--test)")
        repo.log.discard_torn()
        if n_trials > repo.n_trials:
            repo._extend(n_trials)
        return repo

    def differences(self, config: TrialConfig, run_seed: int, robot: RobotDescription | None = None,
                    behaviours: bool = True) -> list[str]:
        """The provenance entries in which this store's trials differ from those a run of
        ``config``, ``run_seed`` and ``robot`` would make: [] when every trial is that run's trial.
        With ``behaviours=False``, which behaviours the trials try does not count (each behaviour
        starts from the same reset world, so a behaviour tried in both gives the same outcome)."""
        robot = robot if robot is not None else RobotDescription.kurt3d()
        want = {"run_seed": run_seed, **provenance(config, robot)}
        have = dict(self._attrs)
        if not behaviours:
            want.pop("behaviours")
            want["trial_config"] = {k: v for k, v in want["trial_config"].items() if k != "behaviours"}
            have["trial_config"] = {k: v for k, v in (have.get("trial_config") or {}).items() if k != "behaviours"}
        return [k for k, v in want.items() if json.dumps(have.get(k), sort_keys=True) != json.dumps(v, sort_keys=True)]

    # ------------------------------------------------------------------ the commit log

    @property
    def attrs(self) -> dict[str, Any]:
        return dict(self._attrs)

    @property
    def n_trials(self) -> int:
        return int(self._attrs["n_trials"])

    @property
    def chunk(self) -> int:
        return int(self._attrs["chunk"])

    @property
    def schema_version(self) -> int:
        return int(self._attrs["schema_version"])

    @property
    def behaviour_names(self) -> list[str]:
        return [b["name"] for b in self._attrs["behaviours"]]

    def array_names(self) -> list[str]:
        """The arrays every commit record has a digest of (the layout's, range images when kept)."""
        return list(self._arrays)

    def chunk_file(self, name: str, c: int) -> Path:
        """The file of an array's chunk c (ChunkReader.file)."""
        return self.chunks.file(name, c)

    def chunk_rows(self, c: int) -> range:
        return range(c * self.chunk, min(self.n_trials, (c + 1) * self.chunk))

    def n_chunks(self) -> int:
        return -(-self.n_trials // self.chunk)

    def commits(self) -> dict[int, Commit]:
        """The commit records by chunk (CommitLog.commits: raises StoreDamageError naming a damaged line)."""
        return self.log.commits()

    def committed_chunks(self) -> set[int]:
        """Chunks named by complete lines of the commit log (raises as :meth:`commits` does)."""
        return set(self.commits())

    def _extend(self, n_trials: int) -> None:
        """Grows the store to n_trials rows: a partly filled last chunk is uncommitted first (it is
        computed again whole), then the arrays grow, then the trial count (each step survives a kill:
        a rerun repeats what is left)."""
        commits = self.commits()
        keep = [c for c in commits.values()
                if (c.start, c.stop) == (c.chunk * self.chunk, min(n_trials, (c.chunk + 1) * self.chunk))]
        if len(keep) != len(commits):
            self.log.rewrite(keep)
        for name in self.array_names():
            a = self._group[name]
            a.resize((n_trials, *a.shape[1:]))
        self._group.attrs["n_trials"] = n_trials
        self._attrs["n_trials"] = n_trials

    # ------------------------------------------------------------------ writing

    def write_chunk(self, c: int, results: Sequence[TrialResult], crash_after: str | None = None) -> None:
        """Writes every row of chunk c, fsyncs its files, then commits it with its digests.
        `crash_after` names an array (or "commit": half a commit line) after which the process kills
        itself (SIGKILL, its whole process group): the crash tests' hook.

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
        sums: dict[str, str] = {}

        def crash() -> None:
            import signal

            os.killpg(os.getpgid(0), signal.SIGKILL)

        def put(name: str, data: Any) -> None:
            array = g[name]
            data = np.asarray(data, dtype=object) if array.dtype.kind in "OTU" else np.asarray(data, array.dtype)
            array[sl] = data
            sums[name] = digest(data)
            if crash_after == name:
                crash()

        put("features", np.stack([r.features for r in ordered]))
        for name in PER_BEHAVIOUR:
            if name in g:  # a store made before an outcome was recorded is extended without it
                put(name, np.stack([getattr(r, name) for r in ordered]))
        put("seeds", np.array([r.seed for r in ordered], dtype=np.int64))
        put("environments", [r.environment_xml for r in ordered])
        put("categories", [",".join(r.categories) for r in ordered])
        if "range_images" in g:
            images = [r.range_image for r in ordered]
            if any(i is None for i in images):
                raise ValueError("this store keeps range images, but a trial came without one")
            put("range_images", np.stack([i for i in images if i is not None]))
        for name in sums:  # the chunk's data reaches the disk before its commit does (a chunk of
            f = self.chunk_file(name, c)  # fill values only, e.g. no success, is not written at all)
            if f.is_file():
                fsync(f)
            for d in f.relative_to(self.path / name).parents:
                if (self.path / name / d).is_dir():
                    fsync(self.path / name / d)
        self.log.append(Commit(c, rows.start, rows.stop, sums), crash if crash_after == "commit" else None)

    # ------------------------------------------------------------------ reading

    def committed(self, commits: dict[int, Commit] | None = None) -> npt.NDArray[np.int64]:
        """Indices of the committed trials, ascending (of these commits: the log's by default)."""
        rows: list[int] = []
        for c in sorted(self.commits() if commits is None else commits):
            rows.extend(self.chunk_rows(c))
        return np.asarray(rows, dtype=np.int64)

    def __len__(self) -> int:
        return len(self.committed())

    def features(self) -> Any:
        """The features array, lazily and unchecked (a Zarr array: index it to read rows); only
        committed rows are meaningful (uncommitted rows read as NaN). :meth:`read` checks digests."""
        return self._group["features"]

    def array(self, name: str) -> Any:
        """Any array of the layout above, lazily and unchecked (:meth:`read` checks digests)."""
        if name not in self._group:
            raise KeyError(f"no array {name!r} in {self.path}; it holds {self.array_names()}")
        return self._group[name]

    def read(self, name: str, trials: Iterable[int] | None = None) -> Any:
        """An array's values on the given committed trials (all committed ones by default), in the
        order asked for, every chunk read checked against its digest.

        Raises
        ------
        KeyError
            When the store holds no such array.
        ValueError
            When a trial asked for is not committed; StoreDamageError when a chunk is damaged.
        """
        return self._read([name], trials)[0]

    def _read(self, names: Sequence[str], trials: Iterable[int] | None) -> list[Any]:
        for name in names:
            self.array(name)  # KeyError naming the arrays there are
        commits = self.commits()
        committed = self.committed(commits)  # the log is parsed once a read
        idx = committed if trials is None else np.asarray(list(trials), dtype=np.int64).reshape(-1)
        missing = np.setdiff1d(idx, committed)
        if missing.size:
            raise ValueError(f"trials {missing[:5].tolist()} are not committed in {self.path}")
        out = []
        for name in names:
            a = self._group[name]
            dtype = np.dtype(object) if a.dtype.kind in "OTU" else a.dtype
            values = np.empty((len(idx), *a.shape[1:]), dtype=dtype)
            chunks = idx // self.chunk
            order = np.argsort(chunks, kind="stable")
            wanted = np.unique(chunks)
            bounds = np.searchsorted(chunks[order], wanted, side="left").tolist() + [len(idx)]
            position = {c: k for k, c in enumerate(wanted.tolist())}
            # Each chunk's rows are taken as its read comes, so that only one read (~64 MB) is held.
            for c, block in self.chunks.iter_values(name, [commits[int(c)] for c in wanted]):
                at = order[bounds[position[c]]:bounds[position[c] + 1]]
                values[at] = np.asarray(block, dtype=dtype)[idx[at] - c * self.chunk]
            out.append(values)
        return out

    def behaviour_index(self, behaviour: str) -> int:
        names = self.behaviour_names
        if behaviour not in names:
            raise KeyError(f"no behaviour {behaviour!r}: the store holds {', '.join(names)}")
        return names.index(behaviour)

    def dataset(self, behaviour: str, trials: Iterable[int] | None = None
                ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.bool_]]:
        """(X, y) for one behaviour: the features and successes of the given committed trials (all
        committed ones by default). Raises as :meth:`datasets` does."""
        X, ys = self.datasets([behaviour], trials)
        return X, ys[behaviour]

    def datasets(self, behaviours: Iterable[str] | None = None, trials: Iterable[int] | None = None
                 ) -> tuple[npt.NDArray[np.float32], dict[str, npt.NDArray[np.bool_]]]:
        """The features of the given committed trials, read once and checked, and each behaviour's
        successes on them (every behaviour of the store by default), in the order asked for. Raises
        KeyError when the store holds no such behaviour, and otherwise as :meth:`read` does."""
        X, Y = self._read(["features", "success"], trials)
        return X, self._by_behaviour(Y, behaviours)

    def successes(self, behaviours: Iterable[str] | None = None, trials: Iterable[int] | None = None
                  ) -> dict[str, npt.NDArray[np.bool_]]:
        """Each behaviour's successes on the given committed trials, as datasets gives them, without
        reading their features."""
        return self._by_behaviour(self.read("success", trials), behaviours)

    def _by_behaviour(self, Y: Any, behaviours: Iterable[str] | None) -> dict[str, npt.NDArray[np.bool_]]:
        names = list(behaviours) if behaviours is not None else self.behaviour_names
        return {name: np.ascontiguousarray(Y[:, self.behaviour_index(name)]) for name in names}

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

    # ------------------------------------------------------------------ checking and mending

    def verify(self, progress: bool = False) -> Verification:
        """Everything wrong with the store: bad commit lines, and committed chunks of any array
        that cannot be decoded or differ from their digests (afford.exploration.integrity.verify)."""
        return verify(self, progress)

    def repair(self) -> list[str]:
        """Keeps only the commits that are well formed and whose chunks are sound, so that resuming
        the run computes the rest again; returns what was wrong (afford.exploration.integrity.repair)."""
        return repair(self)
