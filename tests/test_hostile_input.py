"""A corpus of hostile and careless input: each gives exit 2, one stderr line naming the file
and the field (or the option), no traceback, and writes nothing.

The stderr is captured at the file-descriptor level (``capfd``), so C++ libraries printing
past Python (urdfdom inside Pinocchio) would show up as extra lines.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from test_bad_input import CASES as ARM_CASES
from test_bad_input import GOOD, URDF_BOMB

from dynsim.cli import main

TASK = """\
name: t
waypoints:
  - {position_m: [0.4, 0.0, 0.3], rpy_deg: [180, 0, 0]}
  - {position_m: [0.4, 0.2, 0.3], rpy_deg: [180, 0, 0]}
speed_m_s: 0.5
accel_m_s2: 2.0
"""

#: Nine levels of nine aliases: 9**9 values once expanded, from 9 lines of text.
BOMB = 'a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n' + "".join(
    f"{c}: &{c} [{', '.join([f'*{p}'] * 9)}]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=True))
LONG = "x" * 300


def _arm(edit: Callable[[dict], None] | None = None) -> str:
    data = copy.deepcopy(GOOD)
    if edit:
        edit(data)
    return yaml.safe_dump(data, sort_keys=False)


def _task_with(waypoints: str, extra: str = "") -> str:
    return f"name: t\nwaypoints:\n{waypoints}speed_m_s: 0.5\naccel_m_s2: 2.0\n{extra}"


def _wp(y: float, dwell: float | None = None) -> str:
    tail = "" if dwell is None else f", dwell_s: {dwell}"
    return f"  - {{position_m: [0.4, {y}, 0.3], rpy_deg: [180, 0, 0]{tail}}}\n"


@dataclass
class Case:
    """``argv`` (``{d}`` is the test folder) run on ``files``; the line must hold ``expect``."""

    argv: str
    expect: tuple[str, ...]
    files: dict[str, str] = field(default_factory=dict)
    setup: Callable[[Path], None] | None = None


def _compile_beside(d: Path) -> None:
    assert main(["compile", str(d / "arm.yaml"), "-o", str(d / "arm.urdf")]) == 0


def _user_folder(d: Path) -> None:
    (d / "out").mkdir()
    (d / "out" / "notes.txt").write_text("mine")


def _user_catalog(d: Path) -> None:
    (d / "cat.yaml").write_text("robots:\n  ur5: {spec: arm.yaml, sources: [mine]}\n")


MOTION = "motion ur5 {d}/t.yaml --out {d}/out --no-plots"
COMPILE = "compile {d}/arm.yaml -o {d}/out.urdf"
PLATFORM_IK = "platform ik vibration_simulator --out {d}/out"

HOSTILE = {
    # YAML that safe_load accepts silently
    "duplicate task key": Case(MOTION, ("t.yaml: line 7", "duplicate key 'speed_m_s'",
                                        "first given at line 5"),
                               {"t.yaml": TASK + "speed_m_s: 0.9\n"}),
    "duplicate spec key": Case(COMPILE, ("arm.yaml: line", "duplicate key 'name'"),
                               {"arm.yaml": _arm() + "name: other\n"}),
    "alias bomb in a task": Case(MOTION, ("t.yaml: line", "aliases expand to more than"),
                                 {"t.yaml": TASK + BOMB}),
    "alias bomb in a spec": Case(COMPILE, ("arm.yaml: line", "aliases expand to more than"),
                                 {"arm.yaml": BOMB + _arm()}),
    "recursive alias": Case(MOTION, ("t.yaml: line 1", "refers to the value that contains it"),
                            {"t.yaml": "name: &n [*n]\n"}),
    # tasks
    "bases typo": Case("compare {d}/t.yaml --robots ur5 --no-plots --out {d}/out",
                       ("t.yaml: bases.ur_5: no candidate robot", "did you mean ur5?"),
                       {"t.yaml": TASK + "bases: {ur_5: {position_m: [0, 0, 0]}}\n"}),
    "placements typo": Case("compare {d}/t.yaml --robots ur5 --no-plots --out {d}/out",
                            ("t.yaml: placements.ur_5: no candidate robot", "did you mean ur5?"),
                            {"t.yaml": TASK + "placements: {ur_5: null}\n"}),
    "no motion": Case(MOTION, ("t.yaml: waypoints: all 2 waypoints are the same pose",),
                      {"t.yaml": _task_with(_wp(0.0) * 2)}),
    "dwell at the start": Case(MOTION, ("t.yaml: waypoints[0].dwell_s: the path starts",),
                               {"t.yaml": _task_with(_wp(0.0, 1.0) + _wp(0.2))}),
    "dwell on a repeat": Case(MOTION, ("t.yaml: waypoints[2].dwell_s: the same pose as "
                                       "waypoints[1]",),
                              {"t.yaml": _task_with(_wp(0.0) + _wp(0.2) + _wp(0.2, 0.5))}),
    "every missing field": Case(MOTION, ("t.yaml: waypoints: missing required field, and so "
                                         "are speed_m_s, accel_m_s2",), {"t.yaml": "name: t\n"}),
    "unsampleable move": Case(MOTION, ("t.yaml: waypoints[1]: the move there takes 6.32e-151 s",),
                              {"t.yaml": "name: t\nwaypoints:\n" + _wp(0.0) + _wp(0.1, 1.0)
                               + _wp(0.2) + "speed_m_s: 1.0e+300\naccel_m_s2: 1.0e+300\n"}),
    "newline in a file name": Case("motion ur5 {d}/a\nb.yaml --out {d}/out",
                                   ("a\\nb.yaml: line 7", "duplicate key"),
                                   {"a\nb.yaml": TASK + "speed_m_s: 0.9\n"}),
    # arm specs
    "gear ratio 0": Case(COMPILE, ("arm.yaml: joints[0].motor.gear_ratio: must be non-zero",),
                         {"arm.yaml": _arm(lambda d: d["joints"][0].update(
                             motor={"gear_ratio": 0}))}),
    "arm of no length": Case(COMPILE, ("arm.yaml: joints: every a_m and d_m is 0",),
                             {"arm.yaml": _arm(lambda d: d["joints"][0].update(a_m=0.0))}),
    "limits in degrees": Case(COMPILE, ("joints[0].limits: lower limit must be below upper, "
                                        "got lower_deg 100 >= upper_deg 90",),
                              {"arm.yaml": _arm(lambda d: d["joints"][0]["limits"].update(
                                  lower_deg=100))}),
    # URDFs
    "urdfdom's own complaint": Case("check {d}/dup.urdf --samples 2", (
        "dup.urdf: Pinocchio cannot load the URDF (link 'a' is not unique.)",),
        {"dup.urdf": "<robot name='r'><link name='a'/><link name='b'/><joint name='j' "
         "type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/><limit "
         "lower='-1' upper='1' effort='1' velocity='1'/></joint><link name='a'/></robot>"}),
    "URDF entity bomb": Case("check {d}/bomb.urdf", ("bomb.urdf: refused XML with a DTD",),
                             {"bomb.urdf": URDF_BOMB}),
    # options
    "negative seed": Case("check ur5 --seed -1", ("dynsim check: error: argument --seed",)),
    "huge sample count": Case("check ur5 --samples 100000000",
                              ("dynsim check: error: argument --samples", "10,000")),
    "nan position": Case(PLATFORM_IK + " --position-m nan 0 0", ("argument --position-m",
                                                                 "finite")),
    "infinite length": Case("platform fk vibration_simulator --lengths-m inf 1 1 1 1 1",
                            ("argument --lengths-m", "finite")),
    "empty workspace": Case("platform workspace vibration_simulator --rpy-deg 0 89 0 "
                            "--resolution 15 --out {d}/out",
                            ("--rpy-deg 0 89 0: vibration_simulator reaches no position",)),
    "unknown option": Case("compare --robts ur5",
                           ("dynsim: error: unrecognized arguments: --robts",)),
    # names too long for the file system
    "task name too long": Case(f"motion ur5 {{d}}/{LONG}.yaml --out {{d}}/out",
                               (f"{LONG}.yaml", "File name too long")),
    "spec name too long": Case(f"check {{d}}/{LONG}.yaml", (f"{LONG}.yaml",
                                                           "File name too long")),
    "--out too long": Case(f"motion ur5 --out {{d}}/{LONG}", (f"{LONG}: cannot write the "
                                                              "output folder",
                                                              "File name too long")),
    "-o too long": Case(f"compile {{d}}/arm.yaml -o {{d}}/{LONG}.urdf",
                        (f"{LONG}.urdf", "File name too long"), {"arm.yaml": _arm()}),
    # names that clash and folders that are not dynsim's
    "one robot twice": Case("compare --robots ur5,ur5 --out {d}/out",
                            ("--robots: 'ur5' is given twice",)),
    "a spec and its URDF": Case("compare --robots {d}/arm.yaml,{d}/arm.urdf --out {d}/out",
                                ("arm.urdf", "are both named 'two_link'"),
                                {"arm.yaml": _arm()}, _compile_beside),
    "user catalog clash": Case("check ur5 --catalog {d}/cat.yaml", (
        "cat.yaml: robots.ur5: a bundled catalog robot has this name",),
        {"arm.yaml": _arm()}, _user_catalog),
    "foreign file in --out": Case(MOTION, ("out: holds 'notes.txt', which dynsim did not "
                                           "write",), {"t.yaml": TASK}, _user_folder),
    "--out is a file": Case(PLATFORM_IK, ("out: exists and is not a folder",),
                            {"out": "a file"}),
    "compile over a user file": Case(COMPILE, ("out.urdf: exists and is not a URDF dynsim "
                                               "wrote",), {"arm.yaml": _arm(),
                                                           "out.urdf": "<robot name='mine'/>"}),
    "unknown robot": Case("motion ur_5 --out {d}/out", ("unknown robot 'ur_5'",
                                                        "did you mean ur5?")),
    "unknown platform": Case("platform info vibration_simulater",
                             ("unknown platform 'vibration_simulater'",
                              "did you mean vibration_simulator?")),
    "non-UTF-8 spec": Case(COMPILE, ("arm.yaml: not UTF-8 text",),
                           {"arm.yaml": "name: caf\udce9\n"}),
}


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    """Every entry below ``folder`` with its size and modification time."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = Path(root, name)
            info = path.lstat()
            out[str(path.relative_to(folder))] = (info.st_size if path.is_file() else 0,
                                                  info.st_mtime_ns if path.is_file() else 0)
    return out


def _refused(tmp_path: Path, capfd, argv: list[str]) -> str:
    """Run ``argv``; assert the contract for bad input and return the stderr line."""
    capfd.readouterr()
    before = _snapshot(tmp_path)
    code = main(argv)
    out, err = capfd.readouterr()
    assert code == 2, err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert "Traceback" not in err and out == ""
    assert _snapshot(tmp_path) == before, "bad input wrote something"
    return err


@pytest.mark.parametrize("case", list(HOSTILE), ids=list(HOSTILE))
def test_hostile_input(tmp_path, capfd, case):
    spec = HOSTILE[case]
    for name, text in spec.files.items():
        (tmp_path / name).write_bytes(text.encode("utf-8", "surrogateescape"))
    if spec.setup:
        spec.setup(tmp_path)
    argv = [a.replace("{d}", str(tmp_path)) for a in spec.argv.split(" ")]
    err = _refused(tmp_path, capfd, argv)
    for part in spec.expect:
        assert part in err, err


@pytest.mark.parametrize("case", sorted(ARM_CASES))
def test_bad_arm_specs_of_test_bad_input(tmp_path, capfd, case):
    data, message = ARM_CASES[case]
    path = tmp_path / "arm.yaml"
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    err = _refused(tmp_path, capfd, ["compile", str(path), "-o", str(tmp_path / "o.urdf")])
    assert f"{path}: " in err and message in err


def test_the_bomb_is_what_it_claims():
    data = yaml.safe_load(BOMB)  # safe_load builds it fast, by sharing: 9**9 once walked
    size, node = 1, data["i"]
    while isinstance(node, list):
        size, node = size * len(node), node[0]
    assert size == 9**9
