"""Output folders never lose a user's file and are never left half-written.

The contract (see ``dynsim._io.output``): dynsim writes only into a new, an empty or an
earlier dynsim output folder, whose marker lists the files it wrote; a rerun replaces
exactly those; files are moved in, never the folder renamed (mount points); signals and
failures leave no staging folder, and a killed run's staging folder is removed next time.
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dynsim._io import OUTPUT_MARKER, atomic_directory, check_output_folder
from dynsim.cli import main
from dynsim.errors import DynsimError


def _listing(folder: Path) -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


def _manifest(folder: Path) -> set[str]:
    return set(json.loads((folder / OUTPUT_MARKER).read_text(encoding="utf-8"))["files"])


def _staging(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.rglob(".dynsim-*") if p.name != OUTPUT_MARKER)


def _write(out: Path, files: dict[str, str]) -> None:
    with atomic_directory(out) as tmp:
        for rel, text in files.items():
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp / rel).write_text(text)


def test_user_files_survive_a_rerun(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["compare", "--robots", "ur5", "--no-plots", "--out", str(out)]
    assert main(argv) == 0
    ours = _listing(out)
    assert ours == _manifest(out) | {OUTPUT_MARKER} and "robots/ur5/motion.csv" in ours
    ranking = (out / "ranking.json").read_bytes()
    (out / "notes.txt").write_text("my notes")
    (out / "src").mkdir()
    (out / "src" / "analysis.py").write_text("print('mine')")
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds 'notes.txt', which dynsim did not write" in err
    assert (out / "notes.txt").read_text() == "my notes"
    assert (out / "src" / "analysis.py").read_text() == "print('mine')"
    assert (out / "ranking.json").read_bytes() == ranking  # refused before any work
    (out / "notes.txt").unlink()
    with pytest.raises(DynsimError, match="holds 'src/'"):
        check_output_folder(out)
    (out / "src" / "analysis.py").unlink()
    with pytest.raises(DynsimError, match="holds 'src/'"):  # an empty folder is foreign too
        check_output_folder(out)
    (out / "src").rmdir()
    (out / "robots" / "ur5" / "mine.txt").write_text("deep inside dynsim's own folders")
    with pytest.raises(DynsimError, match="holds 'robots/ur5/mine.txt'"):
        check_output_folder(out)
    (out / "robots" / "ur5" / "mine.txt").unlink()
    (out / "ranking.csv").unlink()
    (out / "ranking.csv").symlink_to(tmp_path)  # a link is never dynsim's
    with pytest.raises(DynsimError, match="holds 'ranking.csv'"):
        check_output_folder(out)


def test_a_rerun_replaces_exactly_its_own_files(tmp_path):
    out = tmp_path / "out"
    _write(out, {"ranking.json": "1", "robots/ur5/motion.csv": "a", "robots/z1/motion.csv": "b"})
    assert _manifest(out) == {"ranking.json", "robots/ur5/motion.csv", "robots/z1/motion.csv"}
    _write(out, {"ranking.json": "2", "robots/ur5/motion.csv": "c"})
    assert _listing(out) == {OUTPUT_MARKER, "ranking.json", "robots/ur5/motion.csv"}
    assert _manifest(out) == {"ranking.json", "robots/ur5/motion.csv"}
    assert (out / "ranking.json").read_text() == "2"
    assert not (out / "robots" / "z1").exists() and _staging(tmp_path) == []


def test_a_failed_write_changes_nothing(tmp_path):
    out = tmp_path / "out"
    _write(out, {"a.txt": "old"})
    with pytest.raises(RuntimeError), atomic_directory(out) as tmp:
        (tmp / "a.txt").write_text("new")
        raise RuntimeError("the computation failed")
    assert (out / "a.txt").read_text() == "old" and _staging(tmp_path) == []
    with pytest.raises(RuntimeError), atomic_directory(tmp_path / "new") as tmp:
        raise RuntimeError
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_marker_without_a_file_list_is_refused(tmp_path):
    old = tmp_path / "old"
    old.mkdir()
    (old / OUTPUT_MARKER).write_text("written by dynsim; this folder may be replaced\n")
    (old / "notes.txt").write_text("added later")
    with pytest.raises(DynsimError, match="does not list the files dynsim wrote"):
        check_output_folder(old)


def test_an_existing_folder_is_never_renamed(tmp_path, monkeypatch):
    """A mount point cannot be renamed (EBUSY): files are moved in, the folder stays."""
    out = tmp_path / "mnt"
    _write(out, {"a.txt": "1"})
    real_rename, real_replace = os.rename, os.replace

    def busy(rename):
        def guarded(src, dst, *args, **kwargs):
            if Path(src) == out or Path(dst) == out:
                raise OSError(errno.EBUSY, "Device or resource busy", str(src))
            return rename(src, dst, *args, **kwargs)
        return guarded

    monkeypatch.setattr(os, "rename", busy(real_rename))
    monkeypatch.setattr(os, "replace", busy(real_replace))
    _write(out, {"b.txt": "2"})
    assert _listing(out) == {OUTPUT_MARKER, "b.txt"} and _staging(tmp_path) == []
    # a folder whose parent cannot take the staging folder: it is built inside, and goes
    monkeypatch.setattr(os, "access", lambda p, mode: Path(p) != tmp_path)
    _write(out, {"c.txt": "3"})
    assert _listing(out) == {OUTPUT_MARKER, "c.txt"} and _staging(tmp_path) == []


@pytest.mark.skipif(sys.platform != "linux" or os.geteuid() != 0, reason="needs mount(8)")
def test_a_real_mount_point(tmp_path):
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "none", str(mnt)],
                      capture_output=True).returncode:
        pytest.skip("mount not permitted here")
    try:
        assert main(["platform", "ik", "symmetric_hexapod", "--out", str(mnt)]) == 0
        assert main(["platform", "ik", "symmetric_hexapod", "--out", str(mnt)]) == 0
        assert _listing(mnt) == {OUTPUT_MARKER, "ik.json", "platform.png"}
        assert _staging(tmp_path) == []
    finally:
        subprocess.run(["umount", str(mnt)], check=True)


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _fake_staging(parent: Path, name: str, pid: int, target: str = "out",
                  marker: bool = True) -> Path:
    import socket

    folder = parent / name
    folder.mkdir()
    (folder / "half-written.csv").write_text("t_s,q")
    if marker:
        (folder / ".dynsim-staging").write_text(json.dumps(
            {"pid": pid, "host": socket.gethostname(), "target": target}))
    return folder


def test_a_killed_runs_staging_folder_is_removed(tmp_path):
    out = tmp_path / "out"
    _write(out, {"a.txt": "1"})
    dead = _dead_pid()
    beside = _fake_staging(tmp_path, ".dynsim-out.k1ll3d.tmp", dead)
    inside = _fake_staging(out, ".dynsim-out.k1ll3d.tmp", dead)
    not_ours = _fake_staging(tmp_path, ".dynsim-out.n0mark.tmp", dead, marker=False)
    other = _fake_staging(tmp_path, ".dynsim-out.0ther.tmp", dead, target="elsewhere")
    check_output_folder(out)  # the killed run's folder inside is not a foreign file
    _write(out, {"b.txt": "2"})
    assert not beside.exists() and not inside.exists()
    assert not_ours.exists() and other.exists()  # not provably dynsim's, or not this target's
    assert _listing(out) == {OUTPUT_MARKER, "b.txt"}


def test_a_live_run_is_not_disturbed(tmp_path):
    out = tmp_path / "out"
    _fake_staging(tmp_path, ".dynsim-out.l1ve.tmp", os.getppid())
    with pytest.raises(DynsimError, match="another dynsim run"), atomic_directory(out):
        pass
    with pytest.raises(DynsimError, match="another dynsim run"):
        check_output_folder(out)  # said before any work, as every bad --out is
    assert (tmp_path / ".dynsim-out.l1ve.tmp").exists()


@pytest.mark.parametrize("signum", [signal.SIGHUP, signal.SIGINT], ids=["SIGHUP", "SIGINT"])
def test_a_signal_while_writing_removes_the_staging_folder(tmp_path, monkeypatch, capsys,
                                                           signum):
    import dynsim._io as io

    real = io.to_json

    def signalled(data):
        os.kill(os.getpid(), signum)
        time.sleep(0.5)  # the handler raises here, inside the output block
        return real(data)

    monkeypatch.setattr(io, "to_json", signalled)
    out = tmp_path / "out"
    code = main(["platform", "ik", "symmetric_hexapod", "--out", str(out)])
    assert code == 128 + signum and "interrupted" in capsys.readouterr().err
    assert os.listdir(tmp_path) == []


def test_sigterm_during_compare_leaves_no_temporary_folder(tmp_path):
    """A real ``dynsim compare`` process, terminated while its staging folder exists."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path), MPLBACKEND="Agg")
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "dynsim", "compare", "--robots",
                             "ur5,ur3", "--out", str(out)], env=env, cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    writing = tmp_path / ".dynsim-out.*.tmp" / "ranking.json"  # the report is being written
    while not list(tmp_path.glob(str(writing.relative_to(tmp_path)))) and proc.poll() is None \
            and time.monotonic() < deadline:
        time.sleep(0.005)
    assert proc.poll() is None, "the run ended before its staging folder was seen"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "interrupted (SIGTERM)" in err and "Traceback" not in err
    assert os.listdir(tmp_path) == []


def test_a_file_added_during_the_run_is_not_overwritten(tmp_path):
    out = tmp_path / "out"
    _write(out, {"a.txt": "1"})
    with pytest.raises(DynsimError, match="'b.txt' appeared during the run"), \
            atomic_directory(out) as tmp:
        (tmp / "a.txt").write_text("2")
        (tmp / "b.txt").write_text("dynsim's")
        (out / "b.txt").write_text("the user's")
    assert (out / "b.txt").read_text() == "the user's" and (out / "a.txt").read_text() == "1"
    assert _manifest(out) == {"a.txt"} and _staging(tmp_path) == []


def test_an_edited_marker_cannot_reach_outside_the_folder(tmp_path):
    out = tmp_path / "out"
    _write(out, {"a.txt": "1"})
    (tmp_path / "precious.txt").write_text("keep")
    marker = json.loads((out / OUTPUT_MARKER).read_text())
    marker["files"].append("../precious.txt")
    (out / OUTPUT_MARKER).write_text(json.dumps(marker))
    with pytest.raises(DynsimError, match="does not list the files dynsim wrote"):
        _write(out, {"b.txt": "2"})
    assert (tmp_path / "precious.txt").read_text() == "keep"
