"""``dynsim platform compare``: the bundled platforms against Table 1, line by line."""

from __future__ import annotations

import csv
import dataclasses
import json

import numpy as np
import pytest
from _stewart_cases import VIBRATION

from dynsim.cli import main
from dynsim.platforms.compare import rank_rows
from dynsim.specs.requirements import load_requirements
from dynsim.stewart import seated_human
from dynsim.stewart.assessment import assess, box_scale, limit_usage, sinusoid_demands
from dynsim.stewart.demand import box_samples, demanded_sinusoids
from dynsim.stewart.spec_sheet import spec_sheet

SHEET = load_requirements("vibration_table1")
SPEC_QUANTITIES = ("motion range", "acceleration", "velocity rms", "actuator force")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One CLI run on every bundled platform, in-process: (exit code, out folder, data)."""
    out = tmp_path_factory.mktemp("pc") / "out"
    code = main(["platform", "compare", "vibration_table1", "--out", str(out),
                 "--workers", "1"])
    data = json.loads((out / "ranking.json").read_text())
    return code, out, {row["name"]: row for row in data["platforms"]}, data


def test_the_simulator_passes_table1_line_for_line_as_platform_spec(run):
    code, _, rows, data = run
    assert code == 0 and data["sheet"] == "vibration_table1" and data["payload"] == "human"
    sim = rows["vibration_simulator"]
    assert sim["feasible"] and sim["reasons"] == []
    mine = [ln for ln in sim["lines"] if ln["quantity"] in SPEC_QUANTITIES]
    spec = spec_sheet(VIBRATION, payload="human")  # its own requirements are Table 1
    assert [(ln["axis"], ln["quantity"]) for ln in mine] == [(r.axis, r.quantity) for r in spec]
    for line, row in zip(mine, spec, strict=True):
        assert line["passed"] == row.passed is True
        assert line["required"] == pytest.approx(row.required, rel=1e-12)
        assert line["available"] == pytest.approx(row.available, rel=1e-12)
    assert all(ln["passed"] is not False for ln in sim["lines"])


def test_the_mathworks_hexapod_fails_with_reasons_that_name_the_lines(run):
    _, _, rows, _ = run
    hexa = rows["symmetric_hexapod"]
    assert not hexa["feasible"] and hexa["rank"] == len(rows)  # the infeasible one ranks last
    failing = [ln for ln in hexa["lines"] if ln["passed"] is False]
    assert len(hexa["reasons"]) == len(failing) > 0
    margin_of = {ln["name"]: ln["margin"] for ln in failing}
    named = [r.split(":")[0] for r in hexa["reasons"]]  # each reason starts with its line
    assert set(named) == set(margin_of)
    assert {"z actuator force", "actuator stroke", "x acceleration", "yaw motion range"} \
        <= set(named)
    worst_first = [margin_of[n] for n in named]
    assert worst_first == sorted(worst_first) and worst_first[-1] < 0
    assert any("sheet's actuators" in w for w in hexa["warnings"])


def test_the_sized_hexapod_meets_table1_with_less_force(run):
    _, _, rows, _ = run
    sized, sim = rows["hexapod_for_vibration_table1"], rows["vibration_simulator"]
    assert sized["feasible"] and sized["reasons"] == []
    assert sized["metrics"]["peak_force_N"] < 0.7 * sim["metrics"]["peak_force_N"]


def test_margins_mean_what_the_lines_say(run):
    _, _, rows, _ = run
    for row in rows.values():
        for ln in row["lines"]:
            if ln["margin"] is None or ln["required"] is None:
                continue
            if ln["sense"] == ">=":
                assert ln["margin"] == pytest.approx(ln["available"] / ln["required"] - 1)
            else:
                assert ln["margin"] == pytest.approx(ln["required"] / ln["available"] - 1)
            assert ln["passed"] == (ln["margin"] >= -1e-6)
        groups = [m for k, m in row["margins"].items() if k != "min" and m is not None]
        assert row["margins"]["min"] == min(groups)


def test_corner_speeds_and_forces_follow_the_physics(run):
    _, _, rows, _ = run
    sim = {(s["axis"], s["label"]): s for s in rows["vibration_simulator"]["sinusoids"]}
    # the x legs lie along x: at the displacement–velocity corner they move at A ω exactly
    corner = sim[("x", "displacement–velocity corner")]
    assert corner["peak_speed_m_s"] == pytest.approx(corner["velocity"], rel=1e-12)
    assert corner["rms_speed_m_s"] == pytest.approx(corner["velocity"] / np.sqrt(2), rel=1e-9)
    agree = next(ln for ln in rows["vibration_simulator"]["lines"]
                 if ln["quantity"] == "model agreement")
    assert agree["passed"] and agree["available"] <= 1e-6


def test_corner_forces_are_newtons_second_law():
    """Massless legs, no friction: at the z corner the three vertical legs share m (g + a)."""
    light = dataclasses.replace(VIBRATION, lower_leg=None, upper_leg=None,
                                viscous_friction=0.0, joint_friction=0.0)
    (corner,) = [s for s in demanded_sinusoids(SHEET)
                 if s.axis == 2 and s.label == "velocity–acceleration corner"]
    (result,), tau = sinusoid_demands(light, [corner], "human")
    mass = 250.0 + seated_human().mass  # plate and subject, COM on the centre line
    assert result.peak_force == pytest.approx(mass * (9.81 + 78.4) / 3, rel=1e-9)
    np.testing.assert_allclose(tau[0, :, 3:], 0.0, atol=1e-6)  # x, y legs idle


def test_outputs(run):
    _, out, rows, _ = run
    names = sorted(p.name for p in out.iterdir())
    assert {"ranking.json", "ranking.csv", "report.md", "margins.png", "envelopes.png"} \
        <= set(names)
    for name in ("margins.png", "envelopes.png"):
        assert (out / name).read_bytes().startswith(b"\x89PNG")
    table = list(csv.DictReader((out / "ranking.csv").open()))
    assert [r["name"] for r in table] == sorted(rows, key=lambda n: rows[n]["rank"])
    assert [r["feasible"] for r in table] == ["True", "True", "False"]
    assert float(table[-1]["force_margin"]) == pytest.approx(
        rows["symmetric_hexapod"]["margins"]["force"], rel=1e-5)
    report = (out / "report.md").read_text()
    best = next(n for n, r in rows.items() if r["rank"] == 1)
    assert f"**Most suitable: {best}**" in report
    assert "![envelopes.png](envelopes.png)" in report
    assert rows["symmetric_hexapod"]["reasons"][0] in report


def test_ranking_criteria_order_feasible_first():
    rows = [{"name": n, "feasible": f, "margins": {"min": m, "force": m},
             "metrics": {"first_mode_Hz": fm, "peak_force_N": pf}}
            for n, f, m, fm, pf in (("a", False, -0.2, 50.0, 9e3), ("b", True, 0.1, 20.0, 15e3),
                                    ("c", True, 0.3, 10.0, 12e3))]

    class Row:
        def __init__(self, row):
            self.row = row

        def as_dict(self):
            return dict(self.row)

    order = {c: [r["name"] for r in rank_rows([Row(r) for r in rows], c)]
             for c in ("min_margin", "first_mode", "peak_force")}
    assert order == {"min_margin": ["c", "b", "a"], "first_mode": ["b", "c", "a"],
                     "peak_force": ["c", "b", "a"]}


def test_payload_and_a_platforms_own_sheet():
    light = dataclasses.replace(SHEET, payload=None)
    heavy = assess(VIBRATION, SHEET, envelope=False, crosscheck=False)
    none = assess(VIBRATION, light, envelope=False, crosscheck=False)
    assert none.metrics["peak_force_N"] < heavy.metrics["peak_force_N"]  # 75 kg less to shake
    assert none.metrics["first_mode_Hz"] > heavy.metrics["first_mode_Hz"]
    # a platform file's own requirements are a sheet too
    own = assess(VIBRATION, VIBRATION.requirements, envelope=False, crosscheck=False)
    assert own.feasible and own.sheet == "sheet"


def test_a_simultaneous_motion_box_reports_its_worst_pose():
    box = np.array([0.03, 0.03, 0.03, np.radians(4), np.radians(4), np.radians(4)])
    small = assess(VIBRATION, dataclasses.replace(SHEET, motion_box=box), envelope=False,
                   crosscheck=False)
    line = next(ln for ln in small.lines if ln.quantity == "motion box")
    samples = box_samples(box)
    held = small.platform
    scale = line.available
    assert line.passed and scale > 1
    assert held.feasible(scale * samples).all()  # reached at the reported scale …
    assert not held.feasible((scale + 2e-4) * samples).all()  # … and not beyond it
    usage, _, _ = limit_usage(held, np.array([line.worst["pose"]]))
    assert usage[0] == pytest.approx(line.worst["usage"]) and 0 < usage[0] < 1
    big = dataclasses.replace(SHEET, motion_box=np.array([0.1, 0.1, 0.1, 0.26, 0.26, 0.26]))
    fail = assess(VIBRATION, big, envelope=False, crosscheck=False)
    bad = next(ln for ln in fail.lines if ln.quantity == "motion box")
    assert not bad.passed and bad.available == pytest.approx(box_scale(fail.platform,
                                                                       box_samples(big.motion_box)))
    assert {r.split(":")[0] for r in fail.reasons[:2]} == {"motion box", "actuator stroke"}


def test_first_mode_requirement_is_a_line():
    sheet = dataclasses.replace(SHEET, first_mode_min=25.0)
    result = assess(VIBRATION, sheet, envelope=False, crosscheck=False)
    line = next(ln for ln in result.lines if ln.group == "first_mode")
    assert line.required == 25.0 and line.available == pytest.approx(
        result.metrics["first_mode_Hz"])
    assert line.passed is False  # 20.4 Hz at yaw +15°: below 25 Hz
    assert any(r.startswith("first natural frequency") for r in result.reasons)


@pytest.mark.parametrize("argv,message", [
    (["compare", "table9"], "unknown requirement sheet 'table9'"),
    (["compare", "vibration_table1", "--platforms", "nope"], "unknown platform 'nope'"),
    (["compare", "vibration_table1", "--criterion", "beauty"], "unknown criterion 'beauty'"),
    (["compare", "vibration_table1", "--workers", "0"], "workers must be >= 1"),
])
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, argv, message):
    code = main(["platform", *argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()
