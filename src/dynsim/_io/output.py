"""Output folders that never lose a user's file and are never left half-written.

An output folder carries a marker, :data:`OUTPUT_MARKER`, listing every file dynsim wrote
into it (its manifest). A rerun into the folder replaces exactly those files; a folder
holding anything else is refused, naming the first foreign file. The checks run twice:
by :func:`check_output_folder` before the computation (the CLI calls it first), and again
when the results are written.

A run builds its files in a staging folder and moves them in only when all are written:

* a new folder: the staging folder is a hidden sibling, renamed into place;
* an existing folder (also a mount point, which cannot be renamed): the files are moved
  in one by one, each an atomic rename, while the marker lists the old and the new files;
  then the old files the new run did not write are removed and the marker lists the new
  ones. At every instant the folder holds only files its marker lists.

Staging folders are named ``.dynsim-<name>.<random>.tmp`` and hold a
:data:`STAGING_MARKER` with the writer's process id; one whose writer is gone (a killed
run) is removed by the next run into the same folder. SIGINT, SIGTERM and SIGHUP (see
:func:`dynsim.cli.main`) unwind through the block and remove the staging folder.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import tempfile
from collections.abc import Iterator
from pathlib import Path

from dynsim._io.files import UMASK, atomic_write_text
from dynsim.errors import DynsimError

#: File dynsim writes into every output folder: the list of the files it wrote there.
OUTPUT_MARKER = ".dynsim-output"

#: File inside a staging folder naming its writer (process id and host).
STAGING_MARKER = ".dynsim-staging"

_STAGING_PREFIX = ".dynsim-"
_STAGING_SUFFIX = ".tmp"
_FORMAT = "dynsim output folder"


def check_output_folder(path: str | os.PathLike[str]) -> Path:
    """Check that dynsim may write the output folder ``path``; return its absolute path.

    Allowed: a folder that does not exist yet (its nearest existing parent must be a
    writable folder), an empty writable folder, or an earlier dynsim output folder that
    holds only the files its marker lists (plus staging folders of killed runs). A
    staging folder is made and removed again: the sure test that the files can be written.

    Raises:
        DynsimError: one line naming the folder (and the first foreign file) and what
            was expected.
    """
    path = _absolute(path)
    try:
        cwd = Path.cwd().resolve()
        if path == cwd or cwd.is_relative_to(path):
            raise DynsimError(f"{path}: refusing to write into the current folder or one "
                              "containing it; give --out a new or an earlier dynsim output "
                              "folder")
        if not _exists(path):
            parent = _existing_parent(path)
            if not parent.is_dir():
                raise DynsimError(f"{path}: {parent} is not a folder; give --out a folder "
                                  "path")
        elif not path.is_dir():
            raise DynsimError(f"{path}: exists and is not a folder; give --out a folder path")
        else:
            if not os.access(path, os.W_OK | os.X_OK):
                raise DynsimError(f"{path}: cannot write the output folder (no permission)")
            foreign = _first_foreign(path, _manifest(path))
            if foreign is not None:
                raise DynsimError(f"{path}: holds {foreign!r}, which dynsim did not write; "
                                  "dynsim writes only into a new, an empty or an earlier "
                                  "dynsim output folder (move the file, or choose another "
                                  "--out)")
    except OSError as err:
        raise DynsimError(f"{path}: cannot write the output folder ({err.strerror})") from err
    _staging_folders(path)  # another run writing it now: said before any work, not after
    shutil.rmtree(_make_staging(path))  # the one sure test that the folder can be written
    return path


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a staging folder whose files become the output folder ``path`` if the block succeeds.

    A failure (or SIGINT/SIGTERM/SIGHUP via the CLI) inside the block removes the staging
    folder and leaves ``path`` as it was. Only a new, an empty or an earlier dynsim output
    folder is written (see :func:`check_output_folder`); the files of an earlier run that
    this one does not write again are removed, every other file is refused up front.

    Raises:
        DynsimError: ``path`` holds a foreign file, or cannot be written.
    """
    path = check_output_folder(path)
    _remove_stale_staging(path)
    staging = _make_staging(path)
    try:
        yield staging
        with _signals_held():
            _commit(staging, path)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


# -- the manifest -----------------------------------------------------------------------------
def _manifest(folder: Path) -> set[str]:
    """Files (relative POSIX paths) the marker of ``folder`` lists; empty if no marker.

    Raises:
        DynsimError: a marker dynsim cannot read (an older dynsim, or edited).
    """
    marker = folder / OUTPUT_MARKER
    if not marker.exists():
        return set()
    try:
        data = json.loads(marker.read_text(encoding="utf-8"))
        files = data["files"] if data.get("format") == _FORMAT else None
        if not isinstance(files, list) or not all(_plain_relative(f) for f in files):
            raise ValueError
    except (ValueError, AttributeError, UnicodeDecodeError) as err:
        raise DynsimError(f"{folder}: its {OUTPUT_MARKER} does not list the files dynsim "
                          "wrote (an older dynsim, or edited); remove the folder or choose "
                          "another --out") from err
    return set(files)


def _plain_relative(name: object) -> bool:
    """``name`` is a relative POSIX path inside its folder (no ``..``, not absolute)."""
    if not isinstance(name, str) or not name or name.startswith("/") or "\\" in name:
        return False
    return all(part not in ("", ".", "..") for part in name.split("/"))


def _write_manifest(folder: Path, files: set[str]) -> None:
    data = {"format": _FORMAT, "note": "written by dynsim: a rerun replaces the files below "
            "and refuses a folder holding any other", "files": sorted(files)}
    atomic_write_text(folder / OUTPUT_MARKER, json.dumps(data, indent=1) + "\n")


def _first_foreign(folder: Path, owned: set[str]) -> str | None:
    """The first entry (sorted, relative) of ``folder`` that is not dynsim's, or None.

    dynsim's are the marker, the files it lists, the folders that lead to them and staging
    folders of killed runs; a link is never dynsim's.

    Raises:
        DynsimError: another dynsim run is writing into ``folder`` right now.
    """
    allowed = owned | {OUTPUT_MARKER}
    dirs_owned = {p.as_posix() for f in owned for p in Path(f).parents}
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        here = Path(root).relative_to(folder)
        for name in sorted(files):
            rel = (here / name).as_posix()
            if rel not in allowed or os.path.islink(os.path.join(root, name)):
                return rel
        for name in list(dirs):
            rel, full = (here / name).as_posix(), Path(root) / name
            if here == Path(".") and _staging_alive(full, folder) is False:
                dirs.remove(name)  # a killed run's leftovers: removed before writing
            elif full.is_symlink():
                return rel
            elif rel not in dirs_owned:
                return rel + "/"
    return None


# -- staging folders --------------------------------------------------------------------------
def _make_staging(path: Path) -> Path:
    """A new staging folder for ``path``: a sibling on the same file system, else inside it."""
    if _exists(path):
        home = path
        parent = path.parent
        with contextlib.suppress(OSError):
            if (os.access(parent, os.W_OK | os.X_OK)
                    and os.stat(parent).st_dev == os.stat(path).st_dev):
                home = parent
    else:
        home = _existing_parent(path)
    try:
        staging = Path(tempfile.mkdtemp(prefix=f"{_STAGING_PREFIX}{path.name[:64]}.",
                                        suffix=_STAGING_SUFFIX, dir=home))
        (staging / STAGING_MARKER).write_text(
            json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                        "target": path.name}) + "\n", encoding="utf-8")
    except OSError as err:
        where = "" if home == path else f" (in {home})"
        raise DynsimError(f"{path}: cannot write the output folder{where}: {err.strerror}"
                          ) from err
    return staging


def _staging_alive(folder: Path, target: Path) -> bool | None:
    """Whether the run writing the staging folder ``folder`` for ``target`` is alive.

    Returns:
        None if ``folder`` is not a staging folder of ``target`` (by name and marker) or
        its writer cannot be told (another host); else whether its process still runs.

    Raises:
        DynsimError: it is alive (another dynsim run is writing ``target``).
    """
    name = folder.name
    if not (name.startswith(f"{_STAGING_PREFIX}{target.name[:64]}.")
            and name.endswith(_STAGING_SUFFIX)) or folder.is_symlink():
        return None
    try:
        info = json.loads((folder / STAGING_MARKER).read_text(encoding="utf-8"))
        pid, host, of = int(info["pid"]), info["host"], info["target"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if of != target.name or host != socket.gethostname():
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    raise DynsimError(f"{target}: another dynsim run (process {pid}) is writing this output "
                      "folder; wait for it or choose another --out")


def _staging_folders(path: Path) -> list[Path]:
    """Staging folders for ``path`` left by killed runs (beside it and inside it).

    Raises:
        DynsimError: one is alive (another dynsim run is writing ``path``).
    """
    places = [path.parent, path] if _exists(path) else [_existing_parent(path)]
    stale = []
    for place in places:
        with contextlib.suppress(OSError):
            stale += [entry for entry in place.iterdir()
                      if entry.is_dir() and _staging_alive(entry, path) is False]
    return stale


def _remove_stale_staging(path: Path) -> None:
    """Remove staging folders for ``path`` left by killed runs (beside it and inside it)."""
    for entry in _staging_folders(path):
        shutil.rmtree(entry, ignore_errors=True)


# -- committing -------------------------------------------------------------------------------
def _commit(staging: Path, path: Path) -> None:
    """Make the files of ``staging`` the content of the output folder ``path``."""
    (staging / STAGING_MARKER).unlink()
    new = {p.relative_to(staging).as_posix() for p in staging.rglob("*")
           if p.is_file() or p.is_symlink()}
    new.discard(OUTPUT_MARKER)
    try:
        if not _exists(path):
            _write_manifest(staging, new)
            os.chmod(staging, 0o777 & ~UMASK)
            path.parent.mkdir(parents=True, exist_ok=True)
            os.rename(staging, path)
            return
        old = _manifest(path)
        clash = sorted(rel for rel in new - old if os.path.lexists(path / rel))
        if clash:  # written there by someone else while dynsim computed
            raise DynsimError(f"{path}: {clash[0]!r} appeared during the run and dynsim did "
                              "not write it; nothing was replaced (move it, or choose another "
                              "--out)")
        _write_manifest(path, old | new)
        for rel in sorted(new):
            target = path / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(staging / rel, target)
        for rel in sorted(old - new):
            with contextlib.suppress(FileNotFoundError):
                (path / rel).unlink()
            _prune_empty_parents(path, Path(rel).parent)
        _write_manifest(path, new)
    except OSError as err:
        raise DynsimError(f"{path}: cannot write the output folder ({err.strerror})") from err


def _prune_empty_parents(root: Path, rel: Path) -> None:
    while rel != Path("."):
        try:
            (root / rel).rmdir()
        except OSError:
            return
        rel = rel.parent


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP back while the files are moved into place."""
    held = {signal.SIGINT, signal.SIGTERM} | ({signal.SIGHUP} if hasattr(signal, "SIGHUP")
                                              else set())
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    before = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)


# -- paths ------------------------------------------------------------------------------------
def _absolute(path: str | os.PathLike[str]) -> Path:
    try:
        return Path(path).resolve()
    except (OSError, RuntimeError) as err:
        raise DynsimError(f"{path}: cannot write the output folder ({err})") from err


def _exists(path: Path) -> bool:
    """Whether ``path`` exists (a dangling link counts); OSError for a name too long etc."""
    try:
        os.lstat(path)
    except FileNotFoundError:
        return False
    return True


def _existing_parent(path: Path) -> Path:
    for parent in path.parents:
        if _exists(parent):
            return parent
    return Path(path.anchor)
