"""Sweeps: the file, rows and errors, resuming, the output folder, a real Dask cluster."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import dynsim
import dynsim.parallel
from dynsim.cli import main
from dynsim.data import TASKS_DIR
from dynsim.errors import SpecError
from dynsim.sweep import load_sweep
from dynsim.sweep import run as sweep_run

SPEC = """\
task: default
robots: [ur10]
vary:
  payload_kg: [0.5, 4.0]
  speed_m_s: [0.5, -1.0]
"""


def write(tmp_path, text, name="sweep.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    spec = write(folder, SPEC)
    return spec, folder / "out", dynsim.sweep(spec, workers=0, out=folder / "out")


def test_rows_values_and_errors(done):
    _, _, result = done
    rows = result.rows
    assert [(r["payload_kg"], r["speed_m_s"], r["robot"]) for r in rows] == [
        (0.5, 0.5, "ur10"), (0.5, -1.0, "ur10"), (4.0, 0.5, "ur10"), (4.0, -1.0, "ur10")]
    good = [r for r in rows if not r["error"]]
    bad = [r for r in rows if r["error"]]
    assert len(good) == 2 and len(bad) == 2 and result.computed == 4
    for row in bad:  # the bad value is named, the sweep went on
        assert "speed_m_s: must be > 0, got -1" in row["error"]
        assert "default.yaml [payload_kg=" in row["error"]
    light, heavy = good
    assert light["rank"] == heavy["rank"] == 1 and light["verdict"] == "feasible"
    # physics: a heavier payload cannot make the same path faster
    assert heavy["min_cycle_time_s"] >= light["min_cycle_time_s"] * (1 - 1e-12)
    assert heavy["peak_torque_ratio"] > light["peak_torque_ratio"]


def test_a_row_is_the_comparison_of_its_combination(done):
    _, _, result = done
    row = result.rows[2]
    task = dynsim.load_task("default")
    from dataclasses import replace

    # a varied payload keeps the part's shape: its inertia scales with the mass
    heavy = replace(task, payload_mass=4.0, speed=0.5,
                    payload_inertia=task.payload_inertia * 4.0 / task.payload_mass)
    (ref,) = dynsim.compare(heavy, ["ur10"], place=False).rows
    for key in ("min_cycle_time_s", "peak_torque_ratio", "energy_J", "binding", "feasible"):
        assert row[key] == ref[key]


def test_output_files(done):
    _, out, result = done
    with open(out / "results.csv") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 4 and list(table[0])[:3] == ["payload_kg", "speed_m_s", "robot"]
    assert float(table[0]["min_cycle_time_s"]) == result.rows[0]["min_cycle_time_s"]
    assert table[1]["error"] and not table[0]["error"]
    from dynsim.evaluation.report import CSV_COLUMNS

    assert set(CSV_COLUMNS) <= set(table[0])  # every column ranking.csv has
    assert float(table[0]["min_clearance_m"]) == result.rows[0]["min_clearance_m"]
    import pyarrow.parquet as pq

    parquet = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["min_cycle_time_s"] for r in parquet] == [r["min_cycle_time_s"]
                                                       for r in result.rows]
    assert parquet[0]["base_position_m"] == [0.0, 0.0, 0.0]
    assert (out / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    info = json.loads((out / "sweep.json").read_text())
    assert info["complete"] and info["done"] == 4 and info["errors"] == 2


def test_a_rerun_skips_the_rows_done(done):
    spec, out, result = done
    again = dynsim.sweep(spec, workers=0, out=out)
    assert again.computed == 0 and again.rows == result.rows


def test_an_interrupted_sweep_resumes(tmp_path, monkeypatch):
    spec = write(tmp_path, SPEC)
    calls = []
    real = sweep_run.run_row

    def flaky(*args):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(sweep_run, "run_row", flaky)
    with pytest.raises(KeyboardInterrupt):
        dynsim.sweep(spec, workers=0, out=tmp_path / "out")
    kept = [json.loads(line) for line in (tmp_path / "out" / "rows.jsonl").open()]
    assert len(kept) == 2  # what was done is kept
    monkeypatch.setattr(sweep_run, "run_row", real)
    rest = dynsim.sweep(spec, workers=0, out=tmp_path / "out")
    assert rest.computed == 2 and len(rest.rows) == 4
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize(("text", "field"), [
    (SPEC.replace("payload_kg:", "payload:"), "vary.payload"),
    (SPEC.replace("  speed_m_s: [0.5, -1.0]\n", "  name: [a, b]\n"), "vary.name"),
    (SPEC.replace("[0.5, 4.0]", "[]"), "vary.payload_kg"),
    ("task: default\nvary: {}\n", "vary"),
    (SPEC.replace("robots: [ur10]", "robots: ur10"), "robots"),
    (SPEC.replace("robots: [ur10]", "robots: [ur10, ur10]"), "robots"),
    (SPEC.replace("robots: [ur10]", "robots: [ur_10]"), "robots[0]"),
    (SPEC.replace("robots: [ur10]", "robots: [nosuch.yaml]"), "robots[0]"),
    (SPEC.replace("[0.5, 4.0]", "[1, 1.0]"), "vary.payload_kg[1]"),
    (SPEC.replace("task: default", "task: t.yaml"), "placements.ur_5"),
    (SPEC + "place: yes please\n", "place"),
    (SPEC + "workers: 3\n", "workers"),
    (SPEC.replace("task: default", "task: missing.yaml"), "task"),
    (SPEC.replace("task: default", "task: bench_top") + "place: true\n", "place"),
])
def test_bad_sweep_files(tmp_path, capsys, text, field):
    task = (TASKS_DIR / "default.yaml").read_text() + "placements: {ur_5: null}\n"
    write(tmp_path, task, "t.yaml")  # a task whose placements name no candidate
    path = write(tmp_path, text)
    with pytest.raises(SpecError) as err:
        load_sweep(path)
    where = tmp_path / "t.yaml" if field.startswith("placements") else path  # the file at fault
    assert str(where) in str(err.value) and f"{field}:" in str(err.value)
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    message = capsys.readouterr().err
    assert message.count("\n") == 1 and "Traceback" not in message
    assert not (tmp_path / "o").exists()


def test_cli_bad_options(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(dynsim.parallel, "CONNECT_TIMEOUT_S", 0.5)
    path = write(tmp_path, SPEC)
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"), "--workers", "-1"]) == 2
    assert "--workers" in capsys.readouterr().err
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"),
                 "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err
    for address in ("foo", "http://localhost:8786"):  # not addresses: one line, exit 2
        assert main(["sweep", str(path), "--out", str(tmp_path / "o"),
                     "--scheduler", address]) == 2
        message = capsys.readouterr().err
        assert "expected a Dask scheduler address" in message and message.count("\n") == 1
    assert not (tmp_path / "o").exists()


# -- a real cluster: `dask scheduler` and two `dask worker` processes on the loopback -----------
TWO_ROWS = """\
task: default
robots: [ur10]
vary:
  payload_kg: [0.5, 2.0]
place: false
"""


@pytest.fixture()
def cluster(tmp_path):
    env = dict(os.environ)
    src = str(Path(dynsim.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([src, env.get("PYTHONPATH", "")])
    info = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--scheduler-file", str(info), *common], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", address, "--host", "127.0.0.1",
                 "--nthreads", "1", "--nworkers", "1", *common], env=env,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from dask.distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
            assert len(client.scheduler_info()["workers"]) == 2
        yield address
    finally:
        for proc in reversed(procs):  # only the processes this test started
            proc.kill()
        for proc in procs:
            proc.wait(timeout=30)


def test_a_real_cluster_gives_the_rows_of_one_local_worker(tmp_path, cluster):
    spec = write(tmp_path, TWO_ROWS)
    remote = dynsim.sweep(spec, scheduler=cluster, out=tmp_path / "remote")
    local = dynsim.sweep(spec, workers=1, out=tmp_path / "local")
    assert remote.computed == local.computed == 2
    assert remote.rows == local.rows
    assert [r["payload_kg"] for r in remote.rows] == [0.5, 2.0] and not remote.errors
    assert (tmp_path / "remote" / "results.csv").read_text() == \
        (tmp_path / "local" / "results.csv").read_text()
