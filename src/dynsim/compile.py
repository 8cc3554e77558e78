"""Xacro -> URDF, cached by a hash of the inputs and written atomically (bottom layer).

The cache folder is ``$DYNSIM_CACHE`` if set, else ``~/.cache/dynsim``. A compiled model is
keyed by the spec file's bytes, the macro's bytes and the dynsim and xacro versions, so an
edit to any of them compiles anew; nothing ever edits a generated URDF.

Every URDF dynsim writes carries a marker comment, :data:`URDF_MARKER`, with the SHA-256
of the rest of the document: a cached file that fails its checksum (truncated, corrupt,
edited) is compiled again, and ``dynsim compile -o FILE`` overwrites FILE only if it is
such an unedited dynsim URDF (or with ``--force``).
"""

from __future__ import annotations

import atexit
import hashlib
import os
import re
import shutil
import tempfile
from importlib import metadata
from pathlib import Path

from dynsim._io import atomic_write_text
from dynsim.data import XACRO_DIR
from dynsim.errors import DynsimError, ModelError

#: Start of the comment dynsim puts on the second line of every URDF it writes.
URDF_MARKER = "<!-- written by dynsim"

_MARKED = re.compile(r"\A(<\?xml[^>]*\?>\n)(" + re.escape(URDF_MARKER)
                     + r"; sha256 ([0-9a-f]{64})[^\n]*-->\n)(.*)\Z", re.DOTALL)


def cache_dir() -> Path:
    """The folder compiled models are kept in (``$DYNSIM_CACHE`` or ``~/.cache/dynsim``)."""
    env = os.environ.get("DYNSIM_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "dynsim"


#: This process's own folder for what the cache folder cannot take (made on first use).
_SCRATCH: list[Path] = []


def write_cached(relative: str, text: str) -> Path:
    """Write ``text`` to ``cache_dir() / relative`` atomically; returns the path written.

    Where the cache folder cannot be written (a read-only home, a full disk), the file goes
    to a temporary folder of this process instead, removed when it exits: a cache that
    cannot be written only costs time, it stops nothing.
    """
    try:
        return atomic_write_text(cache_dir() / relative, text)
    except DynsimError:
        if not _SCRATCH:
            _SCRATCH.append(Path(tempfile.mkdtemp(prefix="dynsim-cache-")))
            atexit.register(shutil.rmtree, _SCRATCH[0], True)
        return atomic_write_text(_SCRATCH[0] / relative, text)


def mark_urdf(text: str) -> str:
    """``text`` (a URDF with an XML declaration) with the dynsim marker after the declaration."""
    head, sep, body = text.partition("\n")
    if not head.startswith("<?xml"):
        head, sep, body = '<?xml version="1.0" ?>', "\n", text
    digest = hashlib.sha256(body.encode("utf-8")).hexdigest()
    return (f"{head}{sep}{URDF_MARKER}; sha256 {digest}; dynsim may overwrite this file, "
            f"edit the spec instead -->\n{body}")


def is_dynsim_urdf(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a URDF dynsim wrote and nobody changed since (marker checksum)."""
    try:
        with open(path, "rb") as fh:
            text = fh.read(64 << 20).decode("utf-8")
    except (OSError, UnicodeDecodeError):
        return False
    match = _MARKED.match(text)
    return bool(match) and hashlib.sha256(match[4].encode("utf-8")).hexdigest() == match[3]


def check_urdf_output(path: str | os.PathLike[str], force: bool = False) -> Path:
    """Check that a URDF may be written to ``path`` before any work is done.

    Allowed: a new file in an existing, writable folder, or an unedited URDF dynsim wrote;
    anything else only with ``force``.

    Raises:
        DynsimError: one line naming ``path`` and what is expected.
    """
    path = Path(path)
    try:
        if path.is_dir():
            raise DynsimError(f"{path}: is a folder; expected a file path")
        if path.exists() and not force and not is_dynsim_urdf(path):
            raise DynsimError(f"{path}: exists and is not a URDF dynsim wrote (or was edited "
                              "since); choose another file, or give --force to overwrite it")
        folder = path.parent if str(path.parent) else Path(".")
        if not folder.is_dir():
            raise DynsimError(f"{path}: the folder {folder} does not exist")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise DynsimError(f"{path}: cannot write into {folder}")
    except OSError as err:
        raise DynsimError(f"{path}: cannot write ({err.strerror})") from err
    return path


def render_xacro(macro: str, spec_path: str | Path, name: str) -> Path:
    """Render ``robots/xacro/<macro>`` with ``spec:=<spec_path> name:=<name>``; cached.

    A cached file that fails its checksum (see :func:`is_dynsim_urdf`) is rendered again.

    Returns:
        Path of the URDF in the cache.

    Raises:
        ModelError: xacro fails on the spec.
    """
    import xacro

    spec_path = Path(spec_path).resolve()
    macro_path = XACRO_DIR / macro
    digest = hashlib.sha256()
    for part in (spec_path.read_bytes(), macro_path.read_bytes(), name.encode(),
                 metadata.version("dynsim").encode(), metadata.version("xacro").encode()):
        digest.update(hashlib.sha256(part).digest())
    relative = f"urdf/{name}-{digest.hexdigest()[:16]}.urdf"
    for folder in (cache_dir(), *_SCRATCH):
        if is_dynsim_urdf(folder / relative):
            return folder / relative
    try:
        doc = xacro.process_file(str(macro_path), mappings={"spec": str(spec_path), "name": name})
    except (xacro.XacroException, OSError, KeyError, TypeError, ValueError) as err:
        raise ModelError(f"{spec_path.name}: xacro {macro} failed: {err}") from err
    return write_cached(relative, mark_urdf(doc.toprettyxml(indent="  ")))
