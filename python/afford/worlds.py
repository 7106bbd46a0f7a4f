"""The worlds shipped with the package (the repository's ``worlds/`` folder, installed beside it)."""

from __future__ import annotations

from pathlib import Path

from afford._core import RobotDescription, World


def worlds_dir() -> Path:
    """The folder holding the shipped worlds and the object library: installed beside the package,
    or, in an editable install (``pip install -e .``), the repository's own ``worlds/``."""
    here = Path(__file__).resolve().parent
    installed = here / "worlds"
    return installed if installed.is_dir() else here.parent.parent / "worlds"


def world_path(name: str | Path) -> Path:
    """Path of a world: a shipped world by name (``"complex_arena"``) or any existing XML file.

    Raises
    ------
    FileNotFoundError
        Naming the shipped worlds when ``name`` is neither.
    """
    path = Path(name)
    if path.suffix == ".xml" and path.is_file():
        return path
    shipped = worlds_dir() / f"{path.stem}.xml"
    if shipped.is_file():
        return shipped
    names = ", ".join(sorted(p.stem for p in worlds_dir().glob("*.xml")))
    raise FileNotFoundError(f"no world '{name}': expected an XML file or one of the shipped worlds: {names}")


def load_world(name: str | Path, robot: RobotDescription | None = None) -> World:
    """Builds a World from a shipped world's name or an XML file, with Kurt3D unless ``robot`` is given."""
    return World.load(str(world_path(name)), robot if robot is not None else RobotDescription.kurt3d())
