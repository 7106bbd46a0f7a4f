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

Integrity. A chunk of rows is written once, whole; its files are fsynced; only then is it committed
by one line of ``commits.log``: ``{"chunk": c, "rows": [start, stop], "sums": {array: digest}}``
with a BLAKE2b-128 digest of every array's values on those rows, ended by a newline and fsynced.
So:

- a kill at any moment leaves every committed chunk whole: a chunk being written is not committed
  and is rewritten whole on resume; a commit line being written is torn (no newline) and is
  discarded on resume;
- a damaged store is never read as valid: every chunk read is checked against its digest (once per
  open), and a deleted or altered chunk file, or a commit line that is malformed, negative,
  repeated or of another chunk's rows, is an error naming the array, chunk, file or line;
- :meth:`Repository.verify` (``afford verify STORE``) checks a whole store, and
  :meth:`Repository.repair` (``afford explore ... --repair``) drops the damaged chunks' commits so
  that the run computes them again, equal bit for bit to a clean run's (a trial is a pure function
  of its index and the run's seed).

A store can be extended: a run of more trials with the same configuration and seed keeps the
committed trials and adds the rest (a partly filled last chunk is computed again, whole).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from afford._core import FeatureLayout, PhysicsConfig, RobotDescription, ScannerConfig
from afford.exploration.trial import TrialConfig, TrialResult
from afford.feature_layout import layout_json

SCHEMA = "afford.exploration"
SCHEMA_VERSION = 2  # 2: commit records are JSON lines with digests; 1 (read only): a chunk index a line
COMMIT_LOG = "commits.log"
#: The largest run a store is made for (10 M trials: ~1.4 TB of features before compression), and
#: the largest chunk (each chunk is held in memory whole before it is written: 1,024 rows ~ 144 MB).
MAX_TRIALS = 10_000_000
MAX_CHUNK = 1024
_PER_BEHAVIOUR = {"success": "bool", "longitudinal": "float32", "lateral": "float32", "heading_change": "float32",
                  "touched": "int16", "blocking_contact": "bool", "simulated_steps": "int16",
                  "remaining_reach": "float32", "remaining_turn": "float32"}
_ARRAYS = ("features", *_PER_BEHAVIOUR, "seeds", "environments", "categories", "range_images")
#: The arrays every store has had since schema 1 (the others came later, or are optional).
_CORE_ARRAYS = ("features", "success", "seeds", "environments", "categories")


#: The file in a store on which its one writer holds an advisory lock (fcntl.flock) for the whole
#: run, and in which it writes its process id; readers take no lock.
WRITER_LOCK = ".writer.lock"


class StoreLockedError(ValueError):
    """A store another process is writing."""


@contextmanager
def writer_lock(path: str | Path) -> Iterator[None]:
    """Holds the store's writer lock while the block runs.

    Raises
    ------
    StoreLockedError
        At once (it does not wait), naming the process that holds it.
    """
    import fcntl

    path = Path(path)
    fd = os.open(path / WRITER_LOCK, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", errors="replace").strip() or "unknown"
            raise StoreLockedError(f"{path} is being written by process {holder} (afford explore): a store has one "
                                   "writer; wait for it to finish or stop it") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock


class StoreDamageError(ValueError):
    """A store whose files disagree with its commit records; the message names what is damaged and
    how to mend it, ``what`` the damage alone (one line of afford verify's report)."""

    def __init__(self, message: str, what: str | None = None) -> None:
        super().__init__(message)
        self.what = what if what is not None else message


@dataclass(frozen=True)
class Commit:
    """One commit record: chunk ``chunk`` holds rows ``start`` .. ``stop - 1``, whose values in each
    array have the digest ``sums[array]`` (no digests in a schema-1 store)."""

    chunk: int
    start: int
    stop: int
    sums: dict[str, str]

    def line(self) -> str:
        return json.dumps({"chunk": self.chunk, "rows": [self.start, self.stop], "sums": self.sums},
                          sort_keys=True, separators=(",", ":")) + "\n"


def digest(values: Any) -> str:
    """BLAKE2b-128 of an array's values (dtype, shape and bytes; strings as UTF-8, length-prefixed)."""
    a = np.asarray(values)
    h = hashlib.blake2b(digest_size=16)
    h.update(repr(a.shape).encode())
    if a.dtype.kind in "OTU":
        h.update(b"str")
        for s in a.ravel().tolist():
            b = str(s).encode("utf-8", "surrogatepass")
            h.update(len(b).to_bytes(8, "little"))
            h.update(b)
    else:
        h.update(a.dtype.str.encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _plain(obj: Any) -> Any:
    """A core config object's readable fields as JSON-able data (for provenance)."""
    if isinstance(obj, (bool, int, float, str)) or obj is None:
        return obj
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    fields = getattr(type(obj), "FIELDS", None)  # the core's own field table, where it has one
    if fields is not None:
        return {name: _plain(getattr(obj, name)) for name in fields}
    out = {}
    for name in dir(obj):
        if name.startswith("_"):
            continue
        value = getattr(obj, name)
        if callable(value):
            continue
        out[name] = _plain(value)
    return out


def robot_from_plain(fields: Any) -> RobotDescription | None:
    """The RobotDescription whose readable fields are ``fields`` (what _plain recorded in a store or
    a model), or None when they do not make one (another layout of fields, a wrong type)."""
    if not isinstance(fields, dict):
        return None
    robot = RobotDescription.kurt3d()
    try:
        for name, value in fields.items():
            if isinstance(value, dict):  # a nested part (the body's prisms): its fields one by one
                part = getattr(robot, name)
                for k, v in value.items():
                    setattr(part, k, v)
                value = part
            setattr(robot, name, value)
    except (AttributeError, TypeError, ValueError):
        return None
    return robot if _plain(robot) == fields else None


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


#: The attributes a store's provenance digest covers: what its trials mean (n_trials is left out,
#: since extending a store changes it and nothing else; the schema is checked on its own).
PROVENANCE = ("run_seed", "chunk", "afford_version", "trial_config", "robot", "physics", "scanner", "feature_layout",
              "behaviours")


def provenance_digest(attrs: dict[str, Any]) -> str:
    """BLAKE2b-128 of the PROVENANCE attributes as canonical JSON (sorted keys, order of lists kept:
    the behaviours' order is what the outcome arrays' columns mean)."""
    plain = json.dumps({k: attrs.get(k) for k in PROVENANCE}, sort_keys=True, separators=(",", ":"))
    return hashlib.blake2b(plain.encode("utf-8"), digest_size=16).hexdigest()


def check_size(n_trials: int, chunk: int) -> None:
    """Refuses a trial count or chunk size a store is not made for, before anything is allocated."""
    if not 1 <= n_trials <= MAX_TRIALS:
        raise ValueError(f"the number of trials must be 1 .. {MAX_TRIALS:,}, got {n_trials:,}")
    if not 1 <= chunk <= MAX_CHUNK:
        raise ValueError(f"the chunk size must be 1 .. {MAX_CHUNK:,} trials, got {chunk:,}")


def _irregular(file: Path) -> str | None:
    """What a chunk's file is when it is neither a regular file nor missing ("a symbolic link", "a
    directory", "a FIFO", "a device", "not a regular file"); None otherwise."""
    import stat

    try:
        mode = os.lstat(file).st_mode
    except FileNotFoundError:
        return None
    if stat.S_ISREG(mode):
        return None
    return ("a symbolic link" if stat.S_ISLNK(mode) else "a directory" if stat.S_ISDIR(mode)
            else "a FIFO" if stat.S_ISFIFO(mode) else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
            else "not a regular file")


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@dataclass
class Verification:
    """What :meth:`Repository.verify` found."""

    problems: list[str]   # one line each, naming the file and line, or the array, chunk and trials
    committed: int        # chunks committed by well-formed records (each checked in every array)
    chunks: int           # chunks of the store
    digests: bool         # False for a schema-1 store: only its commit log could be checked
    torn: bool            # the log ends in a torn line (a commit cut short: no commit, discarded on resume)

    @property
    def sound(self) -> bool:
        return not self.problems


class Repository:
    """An exploration store on disk. Open it with :meth:`create`, :meth:`open` or :meth:`resume`."""

    def __init__(self, path: Path, group: Any) -> None:
        self.path = path
        self._group = group
        self._checked: set[tuple[str, int]] = set()  # (array, chunk) whose digest matched once
        # The attributes and arrays, read once (Zarr reads zarr.json from disk on every access).
        self._attrs: dict[str, Any] = dict(group.attrs)
        self._arrays = sorted(name for name in _ARRAYS if name in group)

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
        for name, dtype in _PER_BEHAVIOUR.items():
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
        attrs = dict(group.attrs)
        if attrs.get("schema") != SCHEMA:
            raise ValueError(f"{path} is not an afford exploration store (schema {attrs.get('schema')!r}, "
                             f"expected {SCHEMA!r})")
        version = attrs.get("schema_version")
        if not isinstance(version, int) or isinstance(version, bool) or version not in (1, SCHEMA_VERSION):
            plain = isinstance(version, int) and not isinstance(version, bool)
            what = f"{version}" if plain else f"the {type(version).__name__} {version!r}"
            raise ValueError(f"{path}/zarr.json: schema_version is {what}; this afford reads the integers 1 and "
                             f"{SCHEMA_VERSION}")
        if mode != "r" and version != SCHEMA_VERSION:
            raise ValueError(f"{path} was written by an older afford (schema version {version}, commits without "
                             f"digests): it can be read, not written; explore into another path")
        if not (path / COMMIT_LOG).is_file():
            raise ValueError(f"{path} has no {COMMIT_LOG}: not an afford exploration store, or damaged")
        for key in ("n_trials", "chunk"):
            value = attrs.get(key)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise StoreDamageError(f"{path}/zarr.json: attribute {key!r} must be a positive integer, got "
                                       f"{value!r}")
        recorded = attrs.get("provenance_digest")
        if recorded is not None and recorded != provenance_digest(attrs):
            raise StoreDamageError(
                f"{path}/zarr.json: the store's provenance (behaviours, robot, scanner, configuration, seed) differs "
                "from its digest: an attribute was edited or damaged, and the outcome arrays' columns or the trials' "
                "meaning can no longer be trusted; restore zarr.json from a copy of the store",
                what=f"provenance differs from its digest ({path}/zarr.json)")
        # An array without its metadata cannot be read, nor recomputed: --repair needs it as much.
        for name in _ARRAYS:
            meta = path / name / "zarr.json"
            if (name in _CORE_ARRAYS or (path / name).exists()) and not meta.is_file():
                raise StoreDamageError(
                    f"{meta} is missing: the store's {name!r} array has no metadata, so none of its trials can be "
                    "read, and --repair cannot recompute it; restore the file from a copy of the store",
                    what=f"{name}: metadata missing ({meta})")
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
        repo._discard_torn_commit()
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
        """The file of an array's chunk c (Zarr v3's default chunk keys: a chunk spans every other axis)."""
        return self.path / name / "c" / str(c) / Path(*(["0"] * (self._group[name].ndim - 1)))

    def chunk_rows(self, c: int) -> range:
        return range(c * self.chunk, min(self.n_trials, (c + 1) * self.chunk))

    def n_chunks(self) -> int:
        return -(-self.n_trials // self.chunk)

    def _parse_line(self, raw: bytes) -> Commit:
        """One complete commit line as a Commit; ValueError says what is wrong with it."""
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as e:
            raise ValueError(f"not UTF-8 ({e.reason} at byte {e.start})") from None
        if self.schema_version == 1:
            if not text.strip().isdigit():
                raise ValueError(f"expected a chunk index, got {text[:60]!r}")
            c = int(text)
            rows = self.chunk_rows(c)
            commit = Commit(c, rows.start, rows.stop, {})
        else:
            try:
                rec = json.loads(text)
            except ValueError:
                raise ValueError(f"expected a JSON commit record, got {text[:60]!r}") from None
            if not isinstance(rec, dict) or set(rec) != {"chunk", "rows", "sums"}:
                raise ValueError(f"expected a record of chunk, rows and sums, got {text[:60]!r}")
            c, rows_, sums = rec["chunk"], rec["rows"], rec["sums"]
            if not isinstance(c, int) or isinstance(c, bool):
                raise ValueError(f"chunk must be an integer, got {c!r}")
            if (not isinstance(rows_, list) or len(rows_) != 2
                    or not all(isinstance(v, int) and not isinstance(v, bool) for v in rows_)):
                raise ValueError(f"rows must be [start, stop], got {rows_!r}")
            if not isinstance(sums, dict) or not all(isinstance(v, str) for v in sums.values()):
                raise ValueError("sums must map every array to its digest")
            commit = Commit(c, rows_[0], rows_[1], dict(sums))
        if not 0 <= commit.chunk < self.n_chunks():
            raise ValueError(f"chunk {commit.chunk} is outside the store's chunks 0 .. {self.n_chunks() - 1}")
        rows = self.chunk_rows(commit.chunk)
        if (commit.start, commit.stop) != (rows.start, rows.stop):
            raise ValueError(f"chunk {commit.chunk} holds rows {rows.start} .. {rows.stop - 1}, the record says "
                             f"{commit.start} .. {commit.stop - 1}")
        if self.schema_version != 1 and set(commit.sums) != set(self.array_names()):
            raise ValueError(f"the record has digests of {sorted(commit.sums)}, the store's arrays are "
                             f"{self.array_names()}")
        return commit

    def _log(self) -> tuple[dict[int, Commit], list[str], int]:
        """(the commits by chunk, what is wrong with the log's lines, the byte length of its complete
        lines). The part after the last newline is a torn write, not a commit, and not a problem."""
        log = self.path / COMMIT_LOG
        data = log.read_bytes()
        complete = data.rfind(b"\n") + 1
        commits: dict[int, Commit] = {}
        first_line: dict[int, int] = {}
        problems = []
        for number, raw in enumerate(data[:complete].split(b"\n")[:-1], start=1):
            try:
                commit = self._parse_line(raw)
            except ValueError as e:
                problems.append(f"{log}: line {number}: {e}")
                continue
            if commit.chunk in commits:
                problems.append(f"{log}: line {number}: chunk {commit.chunk} is committed again (first on line "
                                f"{first_line[commit.chunk]})")
                continue
            commits[commit.chunk], first_line[commit.chunk] = commit, number
        return commits, problems, complete

    def commits(self) -> dict[int, Commit]:
        """The commit records by chunk.

        Raises
        ------
        StoreDamageError
            When a complete line of the log is malformed, out of range or repeated, naming the file
            and line (a torn last line is no commit, and no error).
        """
        commits, problems, _ = self._log()
        if problems:
            raise StoreDamageError(problems[0] + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else "")
                                   + "; afford verify lists the damage, afford explore --repair mends it")
        return commits

    def committed_chunks(self) -> set[int]:
        """Chunks named by complete lines of the commit log (raises as :meth:`commits` does)."""
        return set(self.commits())

    def _discard_torn_commit(self) -> None:
        """Cuts a torn last line off the log, so that the next commit starts on a line of its own."""
        log = self.path / COMMIT_LOG
        complete = self._log()[2]
        if log.stat().st_size != complete:
            os.truncate(log, complete)
            _fsync(log)

    def _rewrite_log(self, commits: Iterable[Commit]) -> None:
        """Replaces the log by these records, atomically (a new file, fsynced, renamed over it)."""
        log = self.path / COMMIT_LOG
        tmp = log.with_name(COMMIT_LOG + ".new")
        with open(tmp, "w") as f:
            f.writelines(c.line() for c in sorted(commits, key=lambda c: c.chunk))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, log)
        _fsync(self.path)

    def _extend(self, n_trials: int) -> None:
        """Grows the store to n_trials rows: a partly filled last chunk is uncommitted first (it is
        computed again whole), then the arrays grow, then the trial count (each step survives a kill:
        a rerun repeats what is left)."""
        commits = self.commits()
        keep = [c for c in commits.values()
                if (c.start, c.stop) == (c.chunk * self.chunk, min(n_trials, (c.chunk + 1) * self.chunk))]
        if len(keep) != len(commits):
            self._rewrite_log(keep)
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
        for name in _PER_BEHAVIOUR:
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
                _fsync(f)
            for d in f.relative_to(self.path / name).parents:
                if (self.path / name / d).is_dir():
                    _fsync(self.path / name / d)
        line = Commit(c, rows.start, rows.stop, sums).line()
        with open(self.path / COMMIT_LOG, "a") as log:
            if crash_after == "commit":
                log.write(line[: len(line) // 2])
                log.flush()
                crash()
            log.write(line)
            log.flush()
            os.fsync(log.fileno())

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

    def _chunk_values(self, name: str, commit: Commit) -> Any:
        """An array's values on a committed chunk's rows, checked against the commit's digest (once
        per open).

        Raises
        ------
        StoreDamageError
            Naming the array, chunk, rows and file, when they cannot be decoded or differ.
        """
        self._check_file_type(name, commit)
        return self._decode(name, commit)

    def _decode(self, name: str, commit: Commit) -> Any:
        """_chunk_values once the chunk's file is known to be a regular file (or missing)."""
        array = self.array(name)
        try:
            values = array[commit.start:commit.stop]
        except Exception as e:  # a torn or flipped compressed chunk: the codec's own error
            raise StoreDamageError(f"{self._where(name, commit)}) cannot be decoded ({type(e).__name__}: {e})") from e
        self._check(name, commit, values)
        return values

    def _check_file_type(self, name: str, commit: Commit) -> None:
        """Raises StoreDamageError when a committed chunk's file is anything but a regular file (a
        symlink to /dev/zero was read until memory ran out, a FIFO hung verify); a missing file is
        left to the digest, which names it."""
        kind = _irregular(self.chunk_file(name, commit.chunk))
        if kind is not None:
            what = f"{self._where(name, commit)}) is {kind}, not a regular file"
            raise StoreDamageError(f"{what}: the store is damaged; afford explore --repair computes it again", what)

    def _where(self, name: str, commit: Commit) -> str:
        """The store, array, chunk, trials and file of a damage message (its closing parenthesis left open)."""
        file = self.chunk_file(name, commit.chunk)
        return (f"{self.path}: array {name!r}, chunk {commit.chunk} (trials {commit.start} .. {commit.stop - 1}, "
                f"file {file.relative_to(self.path)}" + ("" if file.exists() else ", missing"))

    def _chunks_values(self, name: str, commits: Sequence[Commit]) -> dict[int, Any]:
        """An array's values on each of these committed chunks, checked (as _chunk_values). Runs of
        neighbouring chunks are read in one call of up to ~64 MB (Zarr's cost is mostly per call);
        when a run cannot be decoded, its chunks are read one by one to name the damaged one."""
        array = self._group[name]
        row_bytes = max(1, int(np.prod(array.shape[1:], dtype=np.int64)) * max(1, array.dtype.itemsize))
        per_read = max(1, (64 << 20) // (row_bytes * self.chunk))  # chunks per call
        ordered = sorted(commits, key=lambda c: c.chunk)
        runs: list[list[Commit]] = []
        for c in ordered:
            if runs and runs[-1][-1].chunk == c.chunk - 1 and len(runs[-1]) < per_read:
                runs[-1].append(c)
            else:
                runs.append([c])
        out: dict[int, Any] = {}
        for run in runs:
            for c in run:
                self._check_file_type(name, c)
            try:
                block = array[run[0].start:run[-1].stop]
            except Exception:  # a damaged chunk in the run: read each to name it
                for c in run:
                    out[c.chunk] = self._decode(name, c)
                continue
            for c in run:
                values = block[c.start - run[0].start:c.stop - run[0].start]
                self._check(name, c, values)
                out[c.chunk] = values
        return out

    def _check(self, name: str, commit: Commit, values: Any) -> None:
        """Raises StoreDamageError when values differ from the commit's digest (checked once per open)."""
        if commit.sums and (name, commit.chunk) not in self._checked:
            if digest(values) != commit.sums.get(name):
                what = f"{self._where(name, commit)}) differs from its commit record"
                raise StoreDamageError(f"{what}: the store is damaged; afford explore --repair computes it again", what)
            self._checked.add((name, commit.chunk))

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
            blocks = self._chunks_values(name, [commits[int(c)] for c in wanted])
            bounds = np.searchsorted(chunks[order], wanted, side="left").tolist() + [len(idx)]
            for k, c in enumerate(wanted.tolist()):
                at = order[bounds[k]:bounds[k + 1]]
                values[at] = np.asarray(blocks[c], dtype=dtype)[idx[at] - c * self.chunk]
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
        successes on them (every behaviour of the store by default), in the order asked for.

        Raises
        ------
        KeyError
            When the store holds no such behaviour.
        ValueError
            When a trial asked for is not committed; StoreDamageError when a chunk is damaged.
        """
        names = list(behaviours) if behaviours is not None else self.behaviour_names
        columns = [self.behaviour_index(b) for b in names]
        X, Y = self._read(["features", "success"], trials)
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

    # ------------------------------------------------------------------ checking and mending

    def verify(self, progress: bool = False) -> Verification:
        """Everything wrong with the store: bad commit lines, and committed chunks of any array
        that cannot be decoded or differ from their digests."""
        commits, problems, complete = self._log()
        torn = (self.path / COMMIT_LOG).stat().st_size != complete
        self._checked.clear()
        chunks = sorted(commits)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(chunks), unit="chunk", desc="verifying", leave=False)
        step = 64  # chunks read per call, per array
        for at in range(0, len(chunks), step):
            block = [commits[c] for c in chunks[at:at + step]]
            for name in self.array_names():
                try:
                    self._chunks_values(name, block)
                except StoreDamageError:  # which of them: each on its own (the sound ones are cached)
                    for commit in block:
                        try:
                            self._chunks_values(name, [commit])
                        except StoreDamageError as e:
                            problems.append(e.what)
            if bar is not None:
                bar.update(len(block))
        if bar is not None:
            bar.close()
        return Verification(problems, len(chunks), self.n_chunks(), self.schema_version >= 2, torn)

    def repair(self) -> list[str]:
        """Keeps only the commits that are well formed and whose chunks are sound, so that resuming
        the run computes the rest again; returns what was wrong (as :meth:`verify`)."""
        problems = self.verify().problems
        if problems:
            commits, _, _ = self._log()
            damaged = {c for c in commits for name in self.array_names() if (name, c) not in self._checked
                       and commits[c].sums}
            self._rewrite_log(c for k, c in commits.items() if k not in damaged)
            # A damaged chunk that is no regular file (a symlink, FIFO, device or folder in its place)
            # goes, so that writing it again writes a file there, not through a link or into a pipe.
            import shutil

            for c in damaged:
                for name in self.array_names():
                    file = self.chunk_file(name, c)
                    kind = _irregular(file)
                    if kind == "a directory":
                        shutil.rmtree(file)
                    elif kind is not None:
                        file.unlink()
        return problems
