"""Finding, building and running the anchor programs of ``shared/anchors``."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from pathlib import Path


def find_anchors(explicit: str | None = None) -> Path | None:
    """The anchors folder: ``explicit``, else $AFFORD_ANCHORS, else ``shared/anchors`` beside any
    parent of the working directory (the layout of the project's workspace); None if absent."""
    candidates = []
    if explicit:
        candidates.append(Path(explicit))
    if os.environ.get("AFFORD_ANCHORS"):
        candidates.append(Path(os.environ["AFFORD_ANCHORS"]))
    here = Path.cwd().resolve()
    for parent in [here, *here.parents]:
        candidates.append(parent / "shared" / "anchors")
        candidates.append(parent.parent / "shared" / "anchors")
    for c in candidates:
        if (c / "README.md").is_file():
            return c
    if explicit:
        raise FileNotFoundError(
            f"no anchors folder at {explicit}: expected a folder holding README.md and the anchor programs")
    return None


def build_anchor(source: Path, libs: list[str], link: tuple[str, ...] = ()) -> Path:
    """Compiles one anchor program with g++ -O3 -march=native into a cache keyed by its source:
    ``libs`` are pkg-config names, ``link`` extra linker flags (for libraries without a .pc file).

    Raises
    ------
    RuntimeError
        When g++ is missing or the program does not compile, with the compiler's message.
    """
    compiler = shutil.which("g++")
    if compiler is None:
        raise RuntimeError("g++ is needed to build the anchor programs: apt-get install g++")
    digest = hashlib.sha256(source.read_bytes()).hexdigest()[:16]
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "afford" / "anchors"
    cache.mkdir(parents=True, exist_ok=True)
    binary = cache / f"{source.stem}-{digest}"
    if not binary.exists():
        flags = subprocess.run(["pkg-config", "--cflags", "--libs", *libs], check=True, capture_output=True,
                               text=True).stdout.split()
        done = subprocess.run([compiler, "-O3", "-march=native", "-o", str(binary), str(source), *flags, *link],
                              capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"could not build the anchor {source.name}:\n{done.stderr.strip()[-2000:]}")
    return binary


def run_anchor(binary: Path, *args: str) -> str:
    """Runs an anchor program pinned to one thread and returns what it printed."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run([str(binary), *args], check=True, capture_output=True, text=True, env=env,
                          timeout=600).stdout
