"""Atomic file writes, strict JSON, safe XML parsing and a quiet C-level stderr."""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from dynsim.errors import DynsimError, ModelError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The process umask, read once: temporary files are private until they are renamed into
#: place, then get the ordinary permissions a plain ``open`` would have given them.
UMASK = _umask()


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary sibling and ``os.replace``.

    A failure leaves ``path`` as it was and no temporary file behind.

    Raises:
        DynsimError: ``path`` is a folder or its folder cannot be written.
    """
    path = Path(path)
    if path.is_dir():
        raise DynsimError(f"{path}: is a folder; expected a file path")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name[:64]}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise DynsimError(f"{path}: cannot write ({err.strerror})") from err
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o666 & ~UMASK)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return path


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically, as :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def file_stamp(path: str | os.PathLike[str]) -> str:
    """``path`` resolved, with its size and modification time.

    A cache key that changes when the file does (the caches of what is computed from
    files: the 3-D pages' meshes, the collision pairs).

    Raises:
        OSError: the file cannot be read.
    """
    stat = Path(path).stat()
    return f"{Path(path).resolve()}:{stat.st_size}:{stat.st_mtime_ns}"


def safe_filename(name: str) -> str:
    """``name`` usable as one path component: only letters, digits and ``_ . -``, no dot first."""
    clean = re.sub(r"[^A-Za-z0-9_.-]", "_", str(name)).lstrip(".")
    return clean or "unnamed"


def json_ready(obj: Any) -> Any:
    """``obj`` with numpy values made plain and non-finite floats made None (strict JSON)."""
    import math

    import numpy as np

    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_ready(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def to_json(data: Any) -> str:
    """Strict JSON text (indent 2) of ``data``: numpy made plain, non-finite numbers null."""
    import json

    return json.dumps(json_ready(data), indent=2, allow_nan=False, default=str) + "\n"


def parse_xml(text: str, source: str):
    """Parse XML text with protection against entity expansion and external entities.

    Returns:
        The root ``xml.etree.ElementTree.Element``.

    Raises:
        ModelError: the XML is not well formed or declares entities / a DTD.
    """
    import defusedxml.ElementTree as safe_et
    from defusedxml import DefusedXmlException

    try:
        return safe_et.fromstring(text, forbid_dtd=True)
    except DefusedXmlException as err:
        raise ModelError(f"{source}: refused XML with a DTD or entities ({err})") from err
    except safe_et.ParseError as err:
        raise ModelError(f"{source}: not well-formed XML ({err})") from err


class CapturedStderr:
    """What C/C++ code wrote to file descriptor 2 inside :func:`captured_stderr`.

    Attributes:
        text: the captured bytes as text (undecodable bytes replaced).
    """

    text: str = ""

    def first_error(self) -> str:
        """The first line that reads like an error (``Error: ...``), else the first line."""
        lines = [ln.strip() for ln in self.text.splitlines() if ln.strip()]
        for line in lines:
            if line.lower().startswith("error"):
                return line.split(":", 1)[-1].strip()
        return lines[0] if lines else ""


@contextlib.contextmanager
def captured_stderr() -> Iterator[CapturedStderr]:
    """Redirect file descriptor 2 to a temporary file for the block; keep what was written.

    For libraries that print to the C-level stderr (urdfdom prints its parse errors
    before Pinocchio raises), so that dynsim's own one-line error is all the user sees.
    Python's ``sys.stderr`` is flushed first; the redirection is undone on any exit.
    """
    import sys

    captured = CapturedStderr()
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no fd 2 (a daemon): nothing to silence
        yield captured
        return
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured.text = sink.read(1 << 16).decode("utf-8", "replace")
