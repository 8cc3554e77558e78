import os

import numpy as np
import pinocchio as pin
import yourdfpy

from dynsim.compile import cache_dir
from dynsim.data import ROBOTS_DIR
from dynsim.specs.arm import compile_arm

PUMA = ROBOTS_DIR / "arms" / "puma560.yaml"


def test_cached_by_inputs(tmp_path):
    first = compile_arm(PUMA)
    assert first.parent.parent == cache_dir()
    mtime = first.stat().st_mtime_ns
    assert compile_arm(PUMA) == first and first.stat().st_mtime_ns == mtime
    edited = tmp_path / "puma560.yaml"
    edited.write_text(PUMA.read_text().replace("d_m: 0.6718", "d_m: 0.7000"))
    assert compile_arm(edited) != first
    assert not [p for p in first.parent.iterdir() if p.name.endswith(".tmp")]


def test_urdf_valid_for_pinocchio_and_yourdfpy(tmp_path):
    out = compile_arm(PUMA, tmp_path / "puma.urdf")
    model = pin.buildModelFromUrdf(str(out))
    assert model.nq == 6
    urdf = yourdfpy.URDF.load(str(out), load_meshes=False)
    assert urdf.actuated_joint_names == ["waist", "shoulder", "elbow", "wrist_roll",
                                         "wrist_bend", "flange_roll"]
    # the pedestal: at q = 0 the shoulder sits d1 = 0.6718 m above the mounting frame
    data = model.createData()
    pin.forwardKinematics(model, data, np.zeros(6))
    assert np.isclose(data.oMi[2].translation[2], 0.6718)


def test_cache_env_var(tmp_path, monkeypatch):
    monkeypatch.setenv("DYNSIM_CACHE", str(tmp_path / "c"))
    assert cache_dir() == tmp_path / "c"
    assert compile_arm(PUMA).is_relative_to(tmp_path / "c")
    assert os.listdir(tmp_path / "c" / "urdf")


def test_a_corrupt_cached_urdf_is_compiled_again():
    from dynsim.compile import is_dynsim_urdf

    cached = compile_arm(PUMA)
    good = cached.read_text()
    assert is_dynsim_urdf(cached)
    for damage in (good[: len(good) // 2], good.replace("0.6718", "0.6719"), "", "\x00garbage"):
        cached.write_text(damage)
        assert not is_dynsim_urdf(cached)
        assert compile_arm(PUMA) == cached and cached.read_text() == good
    pin.buildModelFromUrdf(str(cached))


def test_compile_output_overwrites_only_its_own_unedited_urdf(tmp_path, capsys):
    from dynsim.cli import main

    out = tmp_path / "puma.urdf"
    assert main(["compile", str(PUMA), "-o", str(out)]) == 0
    first = out.read_text()
    assert main(["compile", str(PUMA), "-o", str(out)]) == 0  # dynsim's own: replaced
    assert out.read_text() == first
    out.write_text(first.replace("<robot", "<!-- my edit -->\n<robot", 1))
    edited = out.read_text()
    capsys.readouterr()
    assert main(["compile", str(PUMA), "-o", str(out)]) == 2
    assert "exists and is not a URDF dynsim wrote" in capsys.readouterr().err
    assert out.read_text() == edited
    assert main(["compile", str(PUMA), "-o", str(out), "--force"]) == 0
    assert out.read_text() == first


def test_a_cache_that_cannot_be_written_only_costs_time(tmp_path, monkeypatch):
    """A read-only cache folder (here: under a file, which even root cannot write into)
    stops nothing: the model is compiled into this process's own temporary folder, and
    found there again."""
    from dynsim import compile as compiling

    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("DYNSIM_CACHE", str(blocked / "cache"))
    monkeypatch.setattr(compiling, "_SCRATCH", [])
    first = compile_arm(PUMA)
    assert compiling.is_dynsim_urdf(first) and not first.is_relative_to(blocked)
    pin.buildModelFromUrdf(str(first))
    assert compile_arm(PUMA) == first  # the same file, not compiled again
    assert blocked.read_text() == "not a folder"
