"""Reading a store's committed chunks, each checked against its commit's digest: a damaged chunk
is never read as valid, and the error names the store, array, chunk, trials and file."""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.exploration.commit_log import Commit, StoreDamageError, digest


def irregular(file: Path, follow_symlinks: bool = False) -> str | None:
    """What a chunk's file is when it is neither a regular file nor missing ("a symbolic link", "a
    directory", "a FIFO", "a device", "not a regular file"); None otherwise. With
    ``follow_symlinks``, what the link leads to (a link to a regular file is one)."""
    import stat

    try:
        mode = (os.stat if follow_symlinks else os.lstat)(file).st_mode
    except FileNotFoundError:
        return None
    if stat.S_ISREG(mode):
        return None
    return ("a symbolic link" if stat.S_ISLNK(mode) else "a directory" if stat.S_ISDIR(mode)
            else "a FIFO" if stat.S_ISFIFO(mode) else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
            else "not a regular file")


class ChunkReader:
    """The values of the committed chunks of the Zarr group ``group`` (the store at ``path``, rows
    in chunks of ``chunk``), each chunk's digest checked once (``checked``: the (array, chunk)
    pairs that matched) until :meth:`forget`."""

    def __init__(self, path: Path, group: Any, chunk: int) -> None:
        self.path = path
        self._group = group
        self._chunk = chunk
        self.checked: set[tuple[str, int]] = set()

    def forget(self) -> None:
        """Checks every chunk again on its next read."""
        self.checked.clear()

    def file(self, name: str, c: int) -> Path:
        """The file of an array's chunk c (Zarr v3's default chunk keys: a chunk spans every other axis)."""
        return self.path / name / "c" / str(c) / Path(*(["0"] * (self._group[name].ndim - 1)))

    def where(self, name: str, commit: Commit) -> str:
        """The store, array, chunk, trials and file of a damage message (its closing parenthesis left open)."""
        file = self.file(name, commit.chunk)
        return (f"{self.path}: array {name!r}, chunk {commit.chunk} (trials {commit.start} .. {commit.stop - 1}, "
                f"file {file.relative_to(self.path)}" + ("" if file.exists() else ", missing"))

    def check_file_type(self, name: str, commit: Commit) -> None:
        """Raises StoreDamageError when a committed chunk's file is anything but a regular file (a
        symlink to /dev/zero was read until memory ran out, a FIFO hung verify); a missing file is
        left to the digest, which names it."""
        kind = irregular(self.file(name, commit.chunk))
        if kind is not None:
            what = f"{self.where(name, commit)}) is {kind}, not a regular file"
            raise StoreDamageError(f"{what}: the store is damaged; afford explore --repair computes it again", what)

    def decode(self, name: str, commit: Commit) -> Any:
        """An array's values on one committed chunk, whose file is known to be a regular file (or
        missing), checked.

        Raises
        ------
        StoreDamageError
            Naming the array, chunk, rows and file, when they cannot be decoded or differ.
        """
        try:
            values = self._group[name][commit.start:commit.stop]
        except Exception as e:  # a torn or flipped compressed chunk: the codec's own error
            raise StoreDamageError(f"{self.where(name, commit)}) cannot be decoded ({type(e).__name__}: {e})") from e
        self.check(name, commit, values)
        return values

    def check(self, name: str, commit: Commit, values: Any) -> None:
        """Raises StoreDamageError when values differ from the commit's digest (checked once)."""
        if commit.sums and (name, commit.chunk) not in self.checked:
            if digest(values) != commit.sums.get(name):
                what = f"{self.where(name, commit)}) differs from its commit record"
                raise StoreDamageError(f"{what}: the store is damaged; afford explore --repair computes it again", what)
            self.checked.add((name, commit.chunk))

    def values(self, name: str, commits: Sequence[Commit]) -> dict[int, Any]:
        """An array's values on each of these committed chunks, checked (raises as :meth:`decode`),
        all held at once (:meth:`iter_values` holds one read at a time)."""
        return dict(self.iter_values(name, commits))

    def iter_values(self, name: str, commits: Sequence[Commit]) -> Iterator[tuple[int, Any]]:
        """(chunk, values) of an array on each of these committed chunks in chunk order, checked
        (raises as :meth:`decode`). Runs of neighbouring chunks are read in one call of up to ~64 MB
        (Zarr's cost is mostly per call), and only that read is held while its chunks are taken;
        when a run cannot be decoded, its chunks are read one by one to name the damaged one."""
        array = self._group[name]
        row_bytes = max(1, int(np.prod(array.shape[1:], dtype=np.int64)) * max(1, array.dtype.itemsize))
        per_read = max(1, (64 << 20) // (row_bytes * self._chunk))  # chunks per call
        ordered = sorted(commits, key=lambda c: c.chunk)
        runs: list[list[Commit]] = []
        for c in ordered:
            if runs and runs[-1][-1].chunk == c.chunk - 1 and len(runs[-1]) < per_read:
                runs[-1].append(c)
            else:
                runs.append([c])
        for run in runs:
            for c in run:
                self.check_file_type(name, c)
            try:
                block = array[run[0].start:run[-1].stop]
            except Exception:  # a damaged chunk in the run: read each to name it
                for c in run:
                    yield c.chunk, self.decode(name, c)
                continue
            for c in run:
                values = block[c.start - run[0].start:c.stop - run[0].start]
                self.check(name, c, values)
                yield c.chunk, values
