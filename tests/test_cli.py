import json

from dynsim.cli import main


def test_check_json_fields(capsys):
    assert main(["check", "puma560", "--samples", "5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    row = data["robots"][0]
    assert row["robot"] == "puma560" and row["passed"] is True
    assert row["fk_max_error"] < 1e-9 and row["tau_max_rel_error"] < 1e-9
    # the numbers printed are the cross-check the Python API computes on the same samples
    from dynsim.serial.crosscheck import cross_check
    from dynsim.serial.robot import load_robot

    api = cross_check(load_robot("puma560"), samples=5).to_dict()
    assert row == {"robot": "puma560", **{k: v for k, v in api.items() if k != "robot"}}
    assert row["cases"] == ["gravity", "no gravity", "payload", "motor"]  # PUMA has motors
    errors = [row[k] for k in ("fk_max_error", "jacobian_max_error", "tau_max_rel_error",
                               "mass_matrix_max_rel_error")]
    assert row["tolerance"] == 1e-9 and all(0.0 <= e <= 1e-9 for e in errors)


def test_check_all_table(capsys):
    assert main(["check", "--all", "--samples", "3"]) == 0
    out = capsys.readouterr().out
    assert "so100" in out and "NO" not in out


def test_check_needs_one_target(capsys):
    assert main(["check"]) == 2
    assert "give a ROBOT or --all" in capsys.readouterr().err


def test_robots_lists_catalog(capsys):
    assert main(["robots", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert rows["ur10"]["dof"] == 6 and rows["panda"]["dof"] == 7 and rows["so100"]["dof"] == 5
    assert rows["ur5"]["payload_kg"] == 5.0
    assert rows["ur5"]["reach_m"] == 0.85  # UR5 data sheet: 850 mm reach, 5 kg payload


def test_robots_json_describes_the_loaded_models(capsys, robot_by_name):
    """Each row is the robot dynsim loads: its DOF and URDF, the catalog's rated figures."""
    import xml.etree.ElementTree as ET

    from dynsim.catalog import catalog

    assert main(["robots", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    entries = catalog()
    assert [r["name"] for r in rows] == list(entries)
    for row in rows:
        robot = robot_by_name(row["name"])
        assert row["dof"] == robot.dof == len(robot.joint_names)
        assert row["reach_m"] == entries[row["name"]].reach_m == robot.reach_m
        assert row["payload_kg"] == robot.payload_kg  # a DH arm's rating is in its spec
        # the URDF named is the one loaded, and it moves the robot's joints
        assert row["urdf"] == str(robot.urdf_path)
        joints = {j.get("name"): j.get("type")
                  for j in ET.parse(row["urdf"]).getroot().findall("joint")}
        assert all(joints[name] in ("revolute", "continuous", "prismatic")
                   for name in robot.joint_names)


def test_python_m_dynsim():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "dynsim", "--version"], capture_output=True,
                         text=True, check=True)
    assert out.stdout.startswith("dynsim ")


def _subparsers(parser):
    import argparse

    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield sub
                yield from _subparsers(sub)


def test_help_lists_the_bundled_tasks_and_presets(capsys):
    from dynsim.specs.platform import available_platforms
    from dynsim.specs.task import available_tasks

    assert main(["--help"]) == 0
    top = capsys.readouterr().out
    assert main(["compare", "--help"]) == 0
    compare = capsys.readouterr().out
    assert main(["platform", "--help"]) == 0
    platform = capsys.readouterr().out
    for task in available_tasks():
        assert task in top and task in compare
    for preset in available_platforms():
        assert preset in top and preset in platform


def test_every_subcommand_has_a_plain_description():
    from dynsim.cli import build_parser

    subs = list(_subparsers(build_parser()))
    assert len(subs) >= 12  # compare robots check compile motion platform + its 6 actions
    for sub in subs:
        text = sub.description or ""
        assert len(text) > 20, f"{sub.prog}: no description"
        for markup in ("``", ":class:", ":func:", ":meth:", ":data:", "**"):
            assert markup not in text, f"{sub.prog}: RST markup {markup!r} in its description"
