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
    """Path of a world: a shipped world by its bare name (``"complex_arena"``), or an XML file
    (any name with a folder or an ``.xml`` suffix), which must exist: a missing file is never
    taken for a shipped world of the same name.

    Raises
    ------
    FileNotFoundError
        Naming the missing file, or the shipped worlds when a bare name is none of them.
    """
    path = Path(name)
    names = ", ".join(sorted(p.stem for p in worlds_dir().glob("*.xml")))
    if path.suffix == ".xml" or len(path.parts) > 1:
        if path.is_file():
            return path
        raise FileNotFoundError(f"no world file {path}: expected an existing XML file, or a shipped world's bare "
                                f"name ({names})")
    shipped = worlds_dir() / f"{path.name}.xml"
    if shipped.is_file():
        return shipped
    raise FileNotFoundError(f"no world '{name}': expected an XML file or one of the shipped worlds: {names}")


def load_world(name: str | Path, robot: RobotDescription | None = None) -> World:
    """Builds a World from a shipped world's name or an XML file, with Kurt3D unless ``robot`` is given."""
    return World.load(str(world_path(name)), robot if robot is not None else RobotDescription.kurt3d())
