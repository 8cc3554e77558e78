"""Bad input: each raises a DynsimError subclass with one clear line; the CLI exits 2."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from dynsim.cli import main
from dynsim.errors import DynsimError, ModelError, SpecError, UnknownRobotError
from dynsim.serial.robot import load_robot
from dynsim.specs.arm import load_arm_spec

GOOD = {
    "name": "two_link",
    "convention": "standard",
    "joints": [
        {"type": "revolute", "a_m": 0.3, "alpha_deg": 0, "d_m": 0.0,
         "limits": {"lower_deg": -90, "upper_deg": 90, "velocity_deg_s": 90, "effort_N_m": 10},
         "link": {"mass_kg": 1.0, "com_m": [-0.15, 0, 0],
                  "inertia_kg_m2": {"ixx": 0.001, "ixy": 0, "ixz": 0, "iyy": 0.01, "iyz": 0,
                                    "izz": 0.01}}},
    ],
}


def _write(tmp_path: Path, data, name="arm.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def _mutate(edit):
    import copy

    data = copy.deepcopy(GOOD)
    edit(data)
    return data


def _link(d):
    return d["joints"][0]["link"]


CASES = {
    "malformed yaml": ("name: [unclosed\n", "invalid YAML"),
    "missing field": (_mutate(lambda d: d.pop("convention")), "convention: missing required"),
    "unit-less key": (_mutate(lambda d: d["joints"][0].update(a=d["joints"][0].pop("a_m"))),
                      "joints[0].a: unknown field (did you mean a_m?)"),
    "negative mass": (_mutate(lambda d: _link(d).update(mass_kg=-1.0)),
                      "joints[0].link.mass_kg: must be >= 0"),
    "triangle inequality": (_mutate(lambda d: _link(d)["inertia_kg_m2"].update(izz=0.5)),
                            "triangle inequality"),
    "non-finite": (_mutate(lambda d: d["joints"][0].update(d_m=float("nan"))),
                   "joints[0].d_m: expected a finite number"),
    "bad convention": (_mutate(lambda d: d.update(convention="craig")), "convention: expected"),
    "limits reversed": (_mutate(lambda d: d["joints"][0]["limits"].update(lower_deg=100)),
                        "lower limit must be below upper"),
    "wrong vector": (_mutate(lambda d: _link(d).update(com_m=[0, 0])),
                     "joints[0].link.com_m: expected a list of 3 numbers"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_arm_spec(tmp_path, case, capsys):
    data, message = CASES[case]
    path = _write(tmp_path, data)
    with pytest.raises(SpecError) as err:
        load_arm_spec(path)
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: ")
    assert message in text
    out = tmp_path / "out.urdf"
    assert main(["compile", str(path), "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert message in captured.err and "Traceback" not in captured.err
    assert not out.exists()


def test_good_spec_compiles(tmp_path):
    out = tmp_path / "out.urdf"
    assert main(["compile", str(_write(tmp_path, GOOD)), "-o", str(out)]) == 0
    assert "<robot name=\"two_link\"" in out.read_text()


def test_unknown_robot_lists_catalog(capsys):
    with pytest.raises(UnknownRobotError) as err:
        load_robot("ur55")
    assert "unknown robot 'ur55'; available:" in str(err.value) and "ur5" in str(err.value)
    assert main(["check", "ur55"]) == 2
    assert "available: " in capsys.readouterr().err


URDF_BOMB = """<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>
<robot name="bomb"><link name="&b;"/></robot>
"""


@pytest.mark.parametrize(("text", "message"), [
    ("<robot name='x'><link name='a'>", "not well-formed XML"),
    (URDF_BOMB, "refused XML with a DTD"),
])
def test_bad_urdf(tmp_path, text, message, capsys):
    path = _write(tmp_path, text, "bad.urdf")
    with pytest.raises(ModelError, match=message):
        load_robot(path)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_missing_file(tmp_path):
    with pytest.raises(DynsimError, match="cannot read file"):
        load_arm_spec(tmp_path / "nope.yaml")


def test_bad_state_shapes(robot_by_name):
    from dynsim.errors import ShapeError

    robot = robot_by_name("ur5")
    with pytest.raises(ShapeError, match=r"q must have shape \(6,\)"):
        robot.forward_kinematics([0.0, 1.0])
    with pytest.raises(ShapeError, match="non-finite"):
        robot.inverse_dynamics([float("inf")] * 6, [0] * 6, [0] * 6)
    with pytest.raises(DynsimError, match="unknown backend"):
        robot.forward_kinematics([0.0] * 6, backend="mujoco")


def test_output_folder_protection(tmp_path, monkeypatch, capsys):
    from dynsim._io import OUTPUT_MARKER, atomic_directory

    precious = tmp_path / "notes"
    precious.mkdir()
    (precious / "keep.txt").write_text("mine")
    with pytest.raises(DynsimError, match="holds 'keep.txt', which dynsim did not write"), \
            atomic_directory(precious):
        pass
    assert (precious / "keep.txt").read_text() == "mine"
    monkeypatch.chdir(precious)
    assert main(["compare", "--robots", "ur5", "--no-plots", "--out", "."]) == 2
    assert "refusing to write into the current folder" in capsys.readouterr().err
    assert (precious / "keep.txt").exists()
    afile = tmp_path / "file.txt"
    afile.write_text("x")
    with pytest.raises(DynsimError, match="is not a folder"), atomic_directory(afile):
        pass
    # an earlier output folder is replaced whole
    out = tmp_path / "out"
    with atomic_directory(out) as tmp:
        (tmp / "a.txt").write_text("1")
    assert (out / OUTPUT_MARKER).exists()
    with atomic_directory(out) as tmp:
        (tmp / "b.txt").write_text("2")
    assert sorted(p.name for p in out.iterdir()) == [OUTPUT_MARKER, "b.txt"]


def test_non_utf8_files(tmp_path, capsys):
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes("name: caf\xe9\n".encode("latin-1"))
    assert main(["compile", str(bad), "-o", str(tmp_path / "x.urdf")]) == 2
    assert "not UTF-8 text" in capsys.readouterr().err
    urdf = tmp_path / "latin1.urdf"
    urdf.write_bytes("<robot name='caf\xe9'/>".encode("latin-1"))
    assert main(["check", str(urdf)]) == 2
    assert "not UTF-8 text" in capsys.readouterr().err


def test_urdf_limits_are_validated(tmp_path):
    text = """<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="{lo}" upper="{hi}" effort="{eff}" velocity="1"/></joint></robot>"""
    for lo, hi, eff, msg in [(1, -1, 1, "lower must be below upper"),
                             (-1, 1, 0, "limit effort must be > 0")]:
        path = _write(tmp_path, text.format(lo=lo, hi=hi, eff=eff), "lim.urdf")
        with pytest.raises(ModelError, match=msg):
            load_robot(path)


def test_compile_to_a_folder(tmp_path, capsys):
    path = _write(tmp_path, GOOD)
    assert main(["compile", str(path), "-o", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err


@pytest.mark.parametrize(("edit", "message"), [
    (lambda d: d.update(name="../../escaped"), "name: expected a plain name"),
    (lambda d: d["joints"][0].update(name="tool_joint"), "joints[0].name: 'tool_joint' is "
     "reserved"),
    (lambda d: d["joints"][0].update(a_m="1e-3"), "1.0e-3, 1.0e+300"),
])
def test_names_and_yaml_numbers(tmp_path, edit, message):
    with pytest.raises(SpecError) as err:
        load_arm_spec(_write(tmp_path, _mutate(edit)))
    assert message in str(err.value)


TASK = """name: t
waypoints:
  - {{position_m: [0.4, 0.0, 0.3], rpy_deg: [180, 0, 0]}}
  - {{position_m: [0.4, {y}, 0.3], rpy_deg: [180, 0, 0]}}
speed_m_s: 0.5
accel_m_s2: 2.0
{extra}
"""


@pytest.mark.parametrize(("extra", "message"), [
    ("cycles: 100000000", "at most 2,000,000 samples"),
    ("sample_period_s: 1.0e-9", "sample_period_s: the path lasts"),
    ("dwell_s: 1.0e+300", "sample_period_s: the path lasts"),
    ("bases: {ur5: null}", "bases.ur5: expected a mapping"),
])
def test_task_size_and_bases(tmp_path, capsys, extra, message):
    path = _write(tmp_path, TASK.format(y=0.2, extra=extra), "task.yaml")
    assert main(["motion", "ur5", str(path), "--out", str(tmp_path / "o"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_a_task_that_holds_still_is_refused(tmp_path, capsys):
    path = _write(tmp_path, TASK.format(y=0.0, extra=""), "hold.yaml")
    assert main(["motion", "ur5", str(path), "--out", str(tmp_path / "o"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "waypoints: all 2 waypoints are the same pose" in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()
