"""Where the bundled robot data live (bottom layer).

The data are the top-level ``robots/`` folder of the source tree (arms, platforms, tasks,
xacro macros, the catalog). A wheel carries them as ``dynsim/robots/``; an editable
install or a source checkout reads them in place.
"""

from __future__ import annotations

import os
from pathlib import Path

from dynsim.errors import UnknownRobotError


def _robots_dir() -> Path:
    installed = Path(__file__).resolve().parent / "robots"
    if installed.is_dir():
        return installed
    return Path(__file__).resolve().parents[2] / "robots"


#: The bundled robot data folder.
ROBOTS_DIR = _robots_dir()
ARMS_DIR = ROBOTS_DIR / "arms"
PLATFORMS_DIR = ROBOTS_DIR / "platforms"
TASKS_DIR = ROBOTS_DIR / "tasks"
XACRO_DIR = ROBOTS_DIR / "xacro"
REQUIREMENTS_DIR = ROBOTS_DIR / "requirements"
CATALOG_PATH = ROBOTS_DIR / "catalog.yaml"

#: File suffixes that make a name a path rather than a bundled name.
PATH_SUFFIXES = (".yaml", ".yml", ".urdf")


def is_path(name_or_path: str | os.PathLike[str]) -> bool:
    """The one rule for "name or path", for robots, tasks and platforms.

    A path has a separator or a YAML/URDF suffix, or names an existing file; anything else
    is a bundled (catalog) name.
    """
    text = os.fspath(name_or_path)
    return (os.sep in text or "/" in text or Path(text).suffix.lower() in PATH_SUFFIXES
            or Path(text).is_file())


def bundled(name: str, folder: Path, kind: str) -> Path:
    """The bundled ``<folder>/<name>.yaml``; UnknownRobotError listing the others if absent."""
    path = folder / f"{name}.yaml"
    if not path.is_file():
        raise UnknownRobotError(name, available(folder), kind=kind)
    return path


def locate(name_or_path: str | os.PathLike[str], folder: Path, kind: str) -> Path:
    """The file a name or path means.

    A path (:func:`is_path`) as given, else the bundled ``<folder>/<name>.yaml``
    (UnknownRobotError listing the others if there is none).
    """
    if is_path(name_or_path):
        return Path(name_or_path)
    return bundled(str(name_or_path), folder, kind)


def available(folder: Path) -> list[str]:
    """Names of the bundled ``*.yaml`` files in ``folder``."""
    return sorted(p.stem for p in folder.glob("*.yaml"))
