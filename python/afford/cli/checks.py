"""What every command's arguments are checked against before any work starts: the bounds of
counts, seeds and steps, UTF-8 and non-empty text, writable outputs (docs/guide/cli.md lists them)."""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any


def write_json(path: str | None, payload: Any) -> None:
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(payload, indent=2) + "\n")


#: Arguments that name a file afford writes, and commands whose --out is a folder it writes into.
_FILE_OUTPUTS = ("json", "png", "picture", "footprint_png", "html", "references_json")
_PNG_OUTPUTS = ("png", "picture", "footprint_png")
_FOLDER_OUT = ("demo", "learn", "navigate", "evaluate", "experiment", "reproduce")


#: Seeds reach the core as unsigned 64-bit integers and numpy's generators; 0 .. 2^63 - 1 fits both.
MAX_SEED = 2**63 - 1
#: The most steps a navigation or evaluation run takes (each keeps its pose and decision).
MAX_STEPS = 100_000
#: systematic: the most configurations per side of each grid (size^2 simulations per sweep; the
#: thesis's is 9).
MAX_SYSTEMATIC_SIZE = 50
#: body-scaling: the width scales of Kurt3D a robot may have (its wheels and scanner must still fit
#: the worlds' geometry).
BODY_SCALES = (0.25, 4.0)
#: body-scaling: the most complex trials each robot explores (and learns from in memory).
MAX_BODY_TRIALS = 50_000


def check_counts(args: argparse.Namespace) -> None:
    """Every command's --workers (processes) and --jobs (threads or processes; -1 every core) in
    1 .. MAX_WORKERS_PER_CORE x the cores, and its --seed in 0 .. MAX_SEED, checked before any work
    starts."""
    from afford.exploration.runner import check_workers

    seed = getattr(args, "seed", None)
    if seed is not None and not 0 <= seed <= MAX_SEED:
        raise ValueError(f"--seed must be an integer 0 .. 2^63 - 1, got {seed}")
    steps = getattr(args, "steps", None)
    if steps is not None and not 1 <= steps <= MAX_STEPS:
        raise ValueError(f"--steps must be an integer 1 .. {MAX_STEPS:,}, got {steps}")

    if getattr(args, "workers", None) is not None:
        check_workers(args.workers, "--workers")
    jobs = getattr(args, "jobs", None)
    if jobs is not None and jobs != -1:
        check_workers(jobs, "--jobs (or -1: every core)")


def check_text(args: argparse.Namespace) -> None:
    """Every string argument is UTF-8 and not empty: a file name of other bytes (which Python
    carries as surrogates) would reach image writers and bindings that cannot take it, and an
    empty value is not the default."""
    for name, value in vars(args).items():
        if not isinstance(value, str) or name in ("func", "command"):
            continue
        flag = "--" + name.replace("_", "-")
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:
            shown = value.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
            raise ValueError(f"{flag if name not in _POSITIONAL else name} {shown!r} is not UTF-8: afford reads and "
                             "writes file names and values as UTF-8; rename it") from None
        if not value.strip():
            raise ValueError(f"{flag if name not in _POSITIONAL else name} is empty: give a value, or leave the "
                             "option out for its default")


#: Arguments naming a results file (JSON) a command reads, with the commands they name one in
#: (learn's --curve is a list of fractions), and the largest such file read (bytes).
_JSON_INPUTS = {"reuse": None, "curve": ("bench",)}
MAX_JSON_BYTES = 1 << 30


def check_inputs(args: argparse.Namespace) -> None:
    """Every results file a command reads is a regular file of at most MAX_JSON_BYTES: a device,
    a FIFO or a directory named there would be read until memory ran out, or forever. A missing
    or unreadable file is left to the command's own read, which names it."""
    for name, commands in _JSON_INPUTS.items():
        value = getattr(args, name, None)
        if not isinstance(value, str) or (commands is not None and args.command not in commands):
            continue
        from afford.exploration.chunks import irregular  # the store's check of its chunk files

        try:
            kind = irregular(Path(value), follow_symlinks=True)
            size = os.stat(value).st_size if kind is None and os.path.exists(value) else 0
        except OSError:
            continue
        if kind is None and size > MAX_JSON_BYTES:
            kind = f"{size:,} bytes, more than any results file afford writes"
        if kind is not None:
            raise ValueError(f"--{name} {value} is {kind}: expected a results file (JSON) afford wrote")


#: Arguments given without a flag (named as such in messages).
_POSITIONAL = ("model", "name", "scan", "source", "store", "suite", "target")


def check_outputs(args: argparse.Namespace) -> None:
    """Every output path is checked before any work: an error after an hour of learning loses it."""

    def writable(path: Path, flag: str, folder: bool) -> None:
        if folder and path.exists() and not path.is_dir():
            raise ValueError(f"{flag} {path} is a file: expected a folder to write into")
        if not folder and path.is_dir():
            raise ValueError(f"{flag} {path} is a folder: expected the path of a file to write")
        ancestor = path if folder else path.parent
        while not ancestor.exists():
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise ValueError(f"{flag} {path}: {ancestor} is a file, so nothing can be written under it")
        if not os.access(ancestor, os.W_OK | os.X_OK):
            raise PermissionError(f"{flag} {path}: {ancestor} is not writable")

    for name in _FILE_OUTPUTS:
        if getattr(args, name, None):
            flag = "--" + name.replace("_", "-")
            writable(Path(getattr(args, name)), flag, folder=False)
            if name in _PNG_OUTPUTS:
                from afford.perception.range_images import png_path

                png_path(getattr(args, name), f"{flag} picture")  # the writers' own check, before any work
    if args.command in _FOLDER_OUT and getattr(args, "out", None):
        writable(Path(args.out), "--out", folder=True)


#: The most seeds one option may name (each is a room or a run of minutes).
MAX_SEEDS = 10_000


def seed_list(text: str, option: str) -> list[int]:
    """Seeds as typed: comma-separated integers or ranges A-B (inclusive), e.g. 1001-1010,2001;
    at most MAX_SEEDS of them (counted before any list is made)."""
    parts: list[range] = []
    for part in text.split(","):
        lo, sep, hi = part.strip().partition("-")
        try:
            parts.append(range(int(lo), int(hi) + 1) if sep else range(int(lo), int(lo) + 1))
        except ValueError:
            raise ValueError(f"{option} must be comma-separated integers or ranges A-B, got {text!r}") from None
    count = sum(len(r) for r in parts)
    if count > MAX_SEEDS:
        raise ValueError(f"{option} names {count:,} seeds, at most {MAX_SEEDS:,}: {text!r}")
    seeds = [s for r in parts for s in r]
    if not seeds or any(not 0 <= s < 2**31 for s in seeds):
        raise ValueError(f"{option} must name seeds in 0 .. 2^31 - 1, got {text!r}")
    return seeds
