"""Checking a store: the attributes it is opened with, every committed chunk against its digest
(afford verify), and the repair that drops damaged commits so that a run computes them again."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from afford.exploration.chunks import ChunkReader, irregular
from afford.exploration.commit_log import COMMIT_LOG, CommitLog, StoreDamageError
from afford.exploration.provenance import provenance_digest
from afford.exploration.store_layout import ARRAYS, CORE_ARRAYS, SCHEMA, SCHEMA_VERSION


class Store(Protocol):
    """What verify and repair read of a store (a Repository)."""

    log: CommitLog
    chunks: ChunkReader

    @property
    def schema_version(self) -> int: ...

    def array_names(self) -> list[str]: ...

    def n_chunks(self) -> int: ...

    def chunk_file(self, name: str, c: int) -> Path: ...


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


def check_attrs(path: Path, attrs: dict[str, Any], mode: str) -> None:
    """Refuses to open the store at ``path`` (attributes ``attrs``, opened in ``mode``) unless it is
    one of afford's exploration stores of a schema this afford reads (2; and 1, without digests,
    for reading only), its sizes and provenance are intact and every array has its metadata.

    Raises
    ------
    ValueError
        When it is not an afford exploration store, or of another schema version;
        StoreDamageError when an attribute, the provenance or an array's metadata is damaged.
    """
    if attrs.get("schema") != SCHEMA:
        raise ValueError(f"{path} is not an afford exploration store (schema {attrs.get('schema')!r}, "
                         f"expected {SCHEMA!r})")
    version = attrs.get("schema_version")
    if not isinstance(version, int) or isinstance(version, bool) or version not in (1, SCHEMA_VERSION):
        is_int = isinstance(version, int) and not isinstance(version, bool)
        what = f"{version}" if is_int else f"the {type(version).__name__} {version!r}"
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
    for name in ARRAYS:
        meta = path / name / "zarr.json"
        if (name in CORE_ARRAYS or (path / name).exists()) and not meta.is_file():
            raise StoreDamageError(
                f"{meta} is missing: the store's {name!r} array has no metadata, so none of its trials can be "
                "read, and --repair cannot recompute it; restore the file from a copy of the store",
                what=f"{name}: metadata missing ({meta})")


def verify(repo: Store, progress: bool = False) -> Verification:
    """Everything wrong with the store ``repo``: bad commit lines, and committed chunks of any array
    that cannot be decoded or differ from their digests."""
    commits, problems, complete = repo.log.read()
    torn = repo.log.torn(complete)
    repo.chunks.forget()
    chunks = sorted(commits)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(chunks), unit="chunk", desc="verifying", leave=False)
    step = 64  # chunks read per call, per array
    for at in range(0, len(chunks), step):
        block = [commits[c] for c in chunks[at:at + step]]
        for name in repo.array_names():
            try:
                repo.chunks.values(name, block)
            except StoreDamageError:  # which of them: each on its own (the sound ones are cached)
                for commit in block:
                    try:
                        repo.chunks.values(name, [commit])
                    except StoreDamageError as e:
                        problems.append(e.what)
        if bar is not None:
            bar.update(len(block))
    if bar is not None:
        bar.close()
    return Verification(problems, len(chunks), repo.n_chunks(), repo.schema_version >= 2, torn)


def repair(repo: Store) -> list[str]:
    """Keeps only the commits of ``repo`` that are well formed and whose chunks are sound, so that
    resuming the run computes the rest again; returns what was wrong (as verify)."""
    problems = verify(repo).problems
    if problems:
        commits, _, _ = repo.log.read()
        damaged = {c for c in commits for name in repo.array_names() if (name, c) not in repo.chunks.checked
                   and commits[c].sums}
        repo.log.rewrite(c for k, c in commits.items() if k not in damaged)
        # A damaged chunk that is no regular file (a symlink, FIFO, device or folder in its place)
        # goes, so that writing it again writes a file there, not through a link or into a pipe.
        import shutil

        for c in damaged:
            for name in repo.array_names():
                file = repo.chunk_file(name, c)
                kind = irregular(file)
                if kind == "a directory":
                    shutil.rmtree(file)
                elif kind is not None:
                    file.unlink()
    return problems
