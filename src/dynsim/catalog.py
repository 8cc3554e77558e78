"""The robot catalog (``robots/catalog.yaml``) and where example-robot-data keeps its URDFs.

A user catalog, a file of the same schema named by ``$DYNSIM_CATALOG`` (or the CLI's
``--catalog FILE``), adds its entries to the bundled ones, so an installed dynsim can be
extended without editing the package. Its ``spec`` paths are relative to its own folder;
a ``urdf`` path is too when the file is there, else it is looked up in example-robot-data
as in the bundled catalog. A name may not appear in both.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from functools import cache
from importlib import metadata
from pathlib import Path

import numpy as np

from dynsim import fields as f
from dynsim._io import read_yaml
from dynsim.data import CATALOG_PATH
from dynsim.errors import ModelError, SpecError

_ERD_PREFIX = "cmeel.prefix/share/example-robot-data/robots"

_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*(?<!\.yaml)(?<!\.yml)(?<!\.urdf)")

#: Environment variable naming a user catalog file whose entries join the bundled ones.
CATALOG_ENV = "DYNSIM_CATALOG"


#: ``limits`` keys of a catalog entry: stem -> (the Chain field it replaces, unit suffixes).
LIMIT_FIELDS = {
    "lower": ("lower", f.ANGLE_UNITS),
    "upper": ("upper", f.ANGLE_UNITS),
    "velocity": ("velocity_limits", f.SPEED_UNITS),
    "effort": ("effort_limits", {"N_m": 1.0}),
}


@dataclass(frozen=True)
class LimitOverride:
    """Per-joint values, cited in the catalog, that replace one of a model's joint limits.

    Attributes:
        attribute: the :class:`~dynsim.serial.chain.Chain` field replaced: ``lower``,
            ``upper``, ``velocity_limits`` or ``effort_limits``.
        field: where the values are written, e.g. ``robots.ur3.limits.effort_N_m``.
        values: one value per joint, base to tip, in SI units [rad | rad/s | N·m], (n,).
    """

    attribute: str
    field: str
    values: np.ndarray


@dataclass(frozen=True)
class CatalogEntry:
    """One candidate robot of the catalog.

    Attributes:
        name: catalog name.
        spec: path of its arm spec (DH robots), or None.
        urdf: path of its URDF (URDF robots), or None.
        tool_frame: link of a URDF robot the flange is fixed to.
        tool: flange pose in ``tool_frame`` (4, 4): dynsim's flange has z pointing out of
            the arm (the approach vector), which not every URDF's last link does.
        payload_kg, reach_m: manufacturer's rated payload [kg] and reach [m], or None.
        limits: cited overrides of the model's joint limits (position, speed, torque).
        limits_source: the citation for ``limits`` (required when there are any).
        sources: citations.
        assumptions: values that are not manufacturer figures, and why they were chosen.
        warnings: doubts about the data a user must see beside the robot's results.
        source: the catalog file the entry is in, as errors name it.
    """

    name: str
    spec: Path | None = None
    urdf: Path | None = None
    tool_frame: str | None = None
    tool: np.ndarray | None = None
    payload_kg: float | None = None
    reach_m: float | None = None
    limits: tuple[LimitOverride, ...] = ()
    limits_source: str | None = None
    sources: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    source: str = "catalog.yaml"


@cache
def example_robot_data_dir() -> Path:
    """The ``robots/`` folder of the installed example-robot-data distribution.

    Raises:
        ModelError: the package is not installed or ships no robots folder.
    """
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as err:
        raise ModelError("example-robot-data is not installed (pip install example-robot-data)"
                         ) from err
    for file in dist.files or ():
        text = str(file)
        if text.startswith(_ERD_PREFIX + "/"):
            return Path(dist.locate_file(_ERD_PREFIX))
    raise ModelError(f"example-robot-data {dist.version} ships no {_ERD_PREFIX} folder")


def catalog() -> dict[str, CatalogEntry]:
    """All catalog entries by name, validated: the bundled ones, then the user catalog's.

    Raises:
        SpecError: an invalid entry, or a user entry named like a bundled one.
    """
    return _merged(os.environ.get(CATALOG_ENV) or None)


@cache
def _merged(user: str | None) -> dict[str, CatalogEntry]:
    out = dict(read_catalog(CATALOG_PATH))
    if user is not None:
        for name, entry in read_catalog(Path(user)).items():
            if name in out:
                raise SpecError(user, f"robots.{name}", "a bundled catalog robot has this name; "
                                "choose another")
            out[name] = entry
    return out


def read_catalog(path: Path) -> dict[str, CatalogEntry]:
    """The entries of a catalog file by name, validated; ``spec`` paths from its folder.

    Raises:
        SpecError: an invalid entry; the message names the file and the field.
    """
    source = CATALOG_PATH.name if path == CATALOG_PATH else str(path)
    data = f.mapping(source, "", read_yaml(path))
    f.check_keys(source, "", data, ("robots",))
    out = {}
    for name, raw in f.mapping(source, "robots", data["robots"]).items():
        at = f"robots.{name}"
        if not isinstance(name, str) or not _NAME.fullmatch(name):
            raise SpecError(source, at, "expected a plain robot name (letters, digits, _ . -, "
                            "not ending in .yaml or .urdf)")
        raw = f.mapping(source, at, raw)
        f.check_keys(source, at, raw, ("sources",),
                     ("spec", "urdf", "tool_frame", "payload_kg", "reach_m", "limits",
                      "description", "tool", "assumptions", "warnings"))
        if ("spec" in raw) == ("urdf" in raw):
            raise SpecError(source, at, "give exactly one of spec or urdf")
        if "spec" in raw and "payload_kg" in raw:
            raise SpecError(source, f"{at}.payload_kg", "a DH arm's rated payload belongs in "
                            "its arm spec (rated_payload_kg), its one source")
        if "urdf" in raw and "tool_frame" not in raw:
            raise SpecError(source, f"{at}.tool_frame", "a URDF entry must name its flange link")
        limits, limits_source = _limits(source, f"{at}.limits", raw.get("limits"))
        opt = {k: f.number(source, f"{at}.{k}", raw[k], minimum=0) for k in ("payload_kg",
               "reach_m") if k in raw}
        out[name] = CatalogEntry(
            name=name,
            spec=path.parent / raw["spec"] if "spec" in raw else None,
            urdf=_urdf_path(path, raw["urdf"]) if "urdf" in raw else None,
            tool_frame=raw.get("tool_frame"),
            tool=f.placement(source, f"{at}.tool", raw["tool"]) if "tool" in raw else None,
            limits=limits,
            limits_source=limits_source,
            sources=_texts(source, f"{at}.sources", raw["sources"]),
            assumptions=_texts(source, f"{at}.assumptions", raw.get("assumptions", [])),
            warnings=_texts(source, f"{at}.warnings", raw.get("warnings", [])),
            source=source,
            **opt,
        )
    return out


def _limits(source: str, at: str, value) -> tuple[tuple[LimitOverride, ...], str | None]:
    """The ``limits`` block of an entry: per-joint overrides and their (required) source."""
    if value is None:
        return (), None
    lim = f.mapping(source, at, value)
    keys = [f"{stem}_{unit}" for stem, (_, units) in LIMIT_FIELDS.items() for unit in units]
    f.check_keys(source, at, lim, ("source",), keys)
    out = []
    for stem, (attribute, units) in LIMIT_FIELDS.items():
        given = [k for k in (f"{stem}_{u}" for u in units) if k in lim]
        if given:
            positive = None if stem in ("lower", "upper") else 0.0
            values = f.angle_vector(source, at, lim, stem, None, units=units,
                                    exclusive_minimum=positive)
            out.append(LimitOverride(attribute, f"{at}.{given[0]}", values))
    if not out:
        raise SpecError(source, at, f"give at least one of {', '.join(keys)}")
    position = {o.attribute: o for o in out if o.attribute in ("lower", "upper")}
    if len(position) == 2:
        lo, hi = position["lower"].values, position["upper"].values
        if lo.shape != hi.shape or not np.all(lo < hi):
            raise SpecError(source, at, "lower and upper must have one value per joint, "
                            "each lower below its upper")
    return tuple(out), f.text(source, f"{at}.source", lim["source"])


def _texts(source: str, at: str, value) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise SpecError(source, at, f"expected a list of strings, got {value!r}")
    return tuple(f.text(source, f"{at}[{i}]", v) for i, v in enumerate(value))
def _urdf_path(catalog_path: Path, value: str) -> Path:
    """A URDF beside the catalog file (absolute), else the path under example-robot-data."""
    local = catalog_path.parent / str(value)
    return local.resolve() if local.is_file() else Path(value)


def resolve_urdf(entry: CatalogEntry) -> Path:
    """Absolute path of a URDF entry's file (beside a user catalog or in example-robot-data)."""
    if entry.urdf is None:
        raise ModelError(f"catalog robot {entry.name!r} is a DH spec, not a URDF")
    path = entry.urdf if entry.urdf.is_absolute() else example_robot_data_dir() / entry.urdf
    if not path.exists():
        raise ModelError(f"robots.{entry.name}.urdf: {path} does not exist (neither beside the "
                         "catalog file nor in example-robot-data)")
    return path
