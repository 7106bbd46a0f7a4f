"""A store's commit log and its one writer's lock.

A chunk of rows is committed by one line of ``commits.log``, written only once the chunk's files
are on disk: ``{"chunk": c, "rows": [start, stop], "sums": {array: digest}}``, a BLAKE2b-128
digest of every array's values on those rows, ended by a newline and fsynced. A line cut short
(no newline) is a commit that did not happen; every complete line is checked for form, range and
repetition, and a damaged one is named by file and line.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

COMMIT_LOG = "commits.log"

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


def fsync(path: Path) -> None:
    """Flushes a file or a folder (its entries) to the disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class ChunkGrid(Protocol):
    """What a commit line is checked against: the store's schema, chunks and arrays."""

    @property
    def schema_version(self) -> int: ...

    def chunk_rows(self, c: int) -> range: ...

    def n_chunks(self) -> int: ...

    def array_names(self) -> list[str]: ...


class CommitLog:
    """The commit log of the store at ``store``, whose lines are checked against ``grid``."""

    def __init__(self, store: Path, grid: ChunkGrid) -> None:
        self.path = store / COMMIT_LOG
        self._store = store
        self._grid = grid

    def parse(self, raw: bytes) -> Commit:
        """One complete commit line as a Commit; ValueError says what is wrong with it."""
        grid = self._grid
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as e:
            raise ValueError(f"not UTF-8 ({e.reason} at byte {e.start})") from None
        if grid.schema_version == 1:
            if not text.strip().isdigit():
                raise ValueError(f"expected a chunk index, got {text[:60]!r}")
            c = int(text)
            rows = grid.chunk_rows(c)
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
        if not 0 <= commit.chunk < grid.n_chunks():
            raise ValueError(f"chunk {commit.chunk} is outside the store's chunks 0 .. {grid.n_chunks() - 1}")
        rows = grid.chunk_rows(commit.chunk)
        if (commit.start, commit.stop) != (rows.start, rows.stop):
            raise ValueError(f"chunk {commit.chunk} holds rows {rows.start} .. {rows.stop - 1}, the record says "
                             f"{commit.start} .. {commit.stop - 1}")
        if grid.schema_version != 1 and set(commit.sums) != set(grid.array_names()):
            raise ValueError(f"the record has digests of {sorted(commit.sums)}, the store's arrays are "
                             f"{grid.array_names()}")
        return commit

    def read(self) -> tuple[dict[int, Commit], list[str], int]:
        """(the commits by chunk, what is wrong with the log's lines, the byte length of its complete
        lines). The part after the last newline is a torn write, not a commit, and not a problem."""
        data = self.path.read_bytes()
        complete = data.rfind(b"\n") + 1
        commits: dict[int, Commit] = {}
        first_line: dict[int, int] = {}
        problems = []
        for number, raw in enumerate(data[:complete].split(b"\n")[:-1], start=1):
            try:
                commit = self.parse(raw)
            except ValueError as e:
                problems.append(f"{self.path}: line {number}: {e}")
                continue
            if commit.chunk in commits:
                problems.append(f"{self.path}: line {number}: chunk {commit.chunk} is committed again (first on line "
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
        commits, problems, _ = self.read()
        if problems:
            raise StoreDamageError(problems[0] + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else "")
                                   + "; afford verify lists the damage, afford explore --repair mends it")
        return commits

    def torn(self, complete: int) -> bool:
        """Whether the log goes on after its ``complete`` bytes of whole lines (read's third value)."""
        return self.path.stat().st_size != complete

    def discard_torn(self) -> None:
        """Cuts a torn last line off the log, so that the next commit starts on a line of its own."""
        complete = self.read()[2]
        if self.torn(complete):
            os.truncate(self.path, complete)
            fsync(self.path)

    def rewrite(self, commits: Iterable[Commit]) -> None:
        """Replaces the log by these records, atomically (a new file, fsynced, renamed over it)."""
        tmp = self.path.with_name(COMMIT_LOG + ".new")
        with open(tmp, "w") as f:
            f.writelines(c.line() for c in sorted(commits, key=lambda c: c.chunk))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        fsync(self._store)

    def append(self, commit: Commit, crash_halfway: Callable[[], None] | None = None) -> None:
        """Commits: the record's line appended and fsynced. ``crash_halfway`` (the crash tests'
        hook) is called once half of the line is written."""
        line = commit.line()
        with open(self.path, "a") as log:
            if crash_halfway is not None:
                log.write(line[: len(line) // 2])
                log.flush()
                crash_halfway()
            log.write(line)
            log.flush()
            os.fsync(log.fileno())
