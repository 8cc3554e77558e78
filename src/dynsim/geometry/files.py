"""Where a URDF's meshes are: ``package://``, ``file://`` and relative references."""

from __future__ import annotations

from pathlib import Path

from dynsim.catalog import example_robot_data_dir
from dynsim.errors import ModelError


def package_roots(urdf: str | Path) -> tuple[Path, ...]:
    """Folders a ``package://name/...`` reference of ``urdf`` may resolve from.

    example-robot-data's ``share`` folder (its URDFs name ``package://example-robot-data``),
    then the URDF's nearest ancestors (a package is usually a few levels up).
    """
    try:
        roots = [example_robot_data_dir().parent.parent]
    except ModelError:
        roots = []
    return tuple(dict.fromkeys(roots + list(Path(urdf).resolve().parents)[:4]))


def resolve_mesh(filename: str, urdf: str | Path) -> Path:
    """The file a URDF mesh reference names.

    Raises:
        ModelError: a ``package://`` reference found under none of :func:`package_roots`.
    """
    if filename.startswith("file://"):
        return Path(filename.removeprefix("file://"))
    if filename.startswith("package://"):
        rest = filename.removeprefix("package://")
        roots = package_roots(urdf)
        for root in roots:
            if (root / rest).exists():
                return root / rest
        raise ModelError(f"{urdf}: mesh {filename} not found under "
                         f"{', '.join(str(r) for r in roots)}")
    return Path(urdf).parent / filename
