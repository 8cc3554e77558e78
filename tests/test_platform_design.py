"""``dynsim platform design``: a found design passes the compare and nothing nearby beats it."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from dynsim.cli import main
from dynsim.platforms.compare import compare_platforms
from dynsim.platforms.design import design, evaluate_design, front_indices
from dynsim.specs.platform import load_platform
from dynsim.specs.requirements import load_requirements
from dynsim.stewart.families import family

SHEET = load_requirements("vibration_table1")
TEMPLATE = load_platform("vibration_simulator")
FIXED = {"platform_radius_m": 0.55, "base_half_angle_deg": 6.2,
         "platform_half_angle_deg": 6.6, "stroke_m": 0.135, "cone_deg": 40.0}
FREE = {"base_radius_m": (0.8, 1.6), "home_height_m": (0.8, 1.6)}


def _bounds_argv() -> list[str]:
    argv = []
    for name, value in FIXED.items():
        argv += ["--bounds", f"{name}={value}"]
    for name, (lo, hi) in FREE.items():
        argv += ["--bounds", f"{name}={lo}:{hi}"]
    return argv


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    """A small search over two hexapod variables, in-process, through the CLI."""
    out = tmp_path_factory.mktemp("design") / "out"
    code = main(["platform", "design", "hexapod", "vibration_table1", "--out", str(out),
                 "--workers", "1", "--seed", "1", "--popsize", "3", "--maxiter", "3",
                 "--polish", "24", *_bounds_argv()])
    return code, out, json.loads((out / "design.json").read_text())


def test_the_design_passes_platform_compare(designed):
    code, out, data = designed
    assert code == 0 and data["feasible"] and data["assessment"]["reasons"] == []
    (written,) = out.glob("*.yaml")
    result = compare_platforms("vibration_table1", [str(written)], workers=1)
    row = result.rows[0]
    assert row["feasible"] and row["reasons"] == [] and result.best is not None
    assert row["metrics"]["peak_force_N"] == pytest.approx(data["objective_value"])
    platform = load_platform(written)
    rebuilt = family("hexapod").build(data["variables"], TEMPLATE)
    np.testing.assert_allclose(platform.base_anchors, rebuilt.base_anchors, rtol=0, atol=1e-15)
    np.testing.assert_allclose(platform.stroke, rebuilt.stroke, rtol=0, atol=1e-15)
    assert {"front.csv", "history.csv", "report.md", "front.png"} <= {p.name for p in
                                                                      out.iterdir()}


def test_a_brute_force_grid_finds_nothing_feasible_and_better(designed):
    _, _, data = designed
    found = data["variables"]
    for name, value in FIXED.items():
        assert found[name] == pytest.approx(value)
    names = family("hexapod").names
    better, feasible = [], 0
    for r in np.linspace(*FREE["base_radius_m"], 6):
        for h in np.linspace(*FREE["home_height_m"], 6):
            values = found | {"base_radius_m": r, "home_height_m": h}
            c = evaluate_design(("hexapod", TEMPLATE, SHEET,
                                 tuple(values[n] for n in names), "force"))
            feasible += c.feasible
            if c.feasible and c.objective < data["objective_value"] * (1 - 1e-9):
                better.append((r, h, c.objective))
    assert feasible >= 10 and better == []


def test_the_front_is_not_dominated(designed):
    _, out, _ = designed
    history = list(csv.DictReader((out / "history.csv").open()))
    front = list(csv.DictReader((out / "front.csv").open()))
    ok = [(float(r["peak_force_N"]), float(r["footprint_m2"])) for r in history
          if r["feasible"] == "True"]
    assert front and len(front) <= len(ok)
    for row in front:
        f, a = float(row["peak_force_N"]), float(row["footprint_m2"])
        assert not any(g <= f and b <= a and (g < f or b < a) for g, b in ok)
    idx = front_indices(np.array([3.0, 1.0, 2.0, 2.0]), np.array([1.0, 3.0, 2.0, 5.0]))
    assert idx.tolist() == [0, 2, 1]


def test_the_search_is_the_same_on_dask_for_a_seed():
    """The same seed gives the same designs in-process and on Dask (a client given here: a
    cluster of threads starts in a second; the CLI's default, processes, runs the same map)."""
    distributed = pytest.importorskip("distributed")
    kwargs = {"bounds": {**FIXED, **FREE}, "seed": 3, "popsize": 2, "maxiter": 1,
              "polish": 4, "verify": False}
    serial = design("hexapod", SHEET, workers=1, **kwargs)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        parallel = design("hexapod", SHEET, client=client, **kwargs)
    assert [c.values for c in serial.history] == [c.values for c in parallel.history]
    assert [c.score for c in serial.history] == [c.score for c in parallel.history]
    assert parallel.executor == "a Dask client" and serial.executor.startswith("in-process")


@pytest.mark.parametrize("argv,message", [
    (["tripod", "vibration_table1"], "unknown design family 'tripod'"),
    (["hexapod", "vibration_table1", "--objective", "beauty"], "--objective: expected one of"),
    (["hexapod", "vibration_table1", "--bounds", "height=1:2"], "unknown variable 'height'"),
    (["hexapod", "vibration_table1", "--bounds", "home_height_m=2:1"], "lower <= upper"),
    (["hexapod", "vibration_table1", "--bounds", "home_height_m"], "expected NAME=LO:HI"),
    (["hexapod", "vibration_table1", "--bounds", "base_radius_m=-1:0"], "must be > 0"),
    (["hexapod", "table9"], "unknown requirement sheet 'table9'"),
])
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, argv, message):
    code = main(["platform", "design", *argv, "--workers", "1", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", [["design", "hexapod", "vibration_table1"],
                                     ["compare", "vibration_table1"]])
def test_a_foreign_output_folder_is_refused_before_any_work(capsys, tmp_path, monkeypatch,
                                                            command):
    import importlib

    def never(*args, **kwargs):
        raise AssertionError("computed before checking --out")

    monkeypatch.setattr(importlib.import_module("dynsim.platforms.design"), "design", never)
    monkeypatch.setattr(importlib.import_module("dynsim.platforms.compare"),
                        "compare_platforms", never)
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert main(["platform", *command, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "notes.txt" in err and err.count("\n") == 1
    assert (out / "notes.txt").read_text() == "mine"
