"""Vibration envelope, Table 1 spec sheet, and the ``envelope``/``spec`` CLI actions."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _stewart_cases import VIBRATION

from dynsim.cli import main
from dynsim.plots.platform import plot_actuator_forces, plot_energy, plot_envelope
from dynsim.stewart.envelope import REGIMES, peak_force, vibration_envelope
from dynsim.stewart.jacobian import jacobian
from dynsim.stewart.requirements import AXES
from dynsim.stewart.simulate import simulate
from dynsim.stewart.spec_sheet import spec_sheet


@pytest.fixture(scope="module")
def envelope():
    return vibration_envelope(VIBRATION)


def test_envelope_shape_and_regimes(envelope):
    assert envelope.amplitude.shape == (6, 200)
    np.testing.assert_allclose(envelope.frequencies[[0, -1]], [0.1, 60.0])
    assert envelope.velocity_limit == pytest.approx(np.sqrt(2.0))
    assert np.all(envelope.amplitude > 0)
    assert np.all(envelope.amplitude <= envelope.limits[0] + 1e-15)
    for j in range(6):
        names = envelope.regime_names(AXES[j])
        assert names[0] == "stroke" and names[-1] == "force"
    assert set(np.unique(envelope.regime)) <= set(range(len(REGIMES)))


def test_velocity_limited_amplitude_reaches_the_peak_speed(envelope):
    j = AXES.index("z")
    k = int(np.nonzero(envelope.regime[j] == 1)[0][0])
    amp, w = envelope.amplitude[j, k], envelope.omega[k]
    th = np.linspace(0, 2 * np.pi, 512, endpoint=False)
    x = np.zeros((th.size, 6))
    xd = np.zeros((th.size, 6))
    x[:, j], xd[:, j] = amp * np.sin(th), amp * w * np.cos(th)
    speed = np.abs(np.einsum("tij,tj->ti", jacobian(VIBRATION, x), xd)).max()
    assert speed == pytest.approx(envelope.velocity_limit, rel=2e-3)


@pytest.mark.parametrize("axis", ["x", "z", "pitch"])
def test_force_limited_amplitude_reaches_the_force_rating(envelope, axis):
    j = AXES.index(axis)
    k = int(np.nonzero(envelope.regime[j] == 2)[0][-1])
    force = peak_force(VIBRATION, j, envelope.amplitude[j, k], envelope.frequencies[k])
    assert force == pytest.approx(envelope.force_limit, rel=5e-3)


def test_payload_lowers_the_force_limited_envelope(envelope):
    bare = vibration_envelope(VIBRATION, frequencies=[60.0], payload=None)
    assert np.all(bare.amplitude[:, 0] > envelope.amplitude[:, -1])


def test_spec_sheet_rows(envelope):
    rows = spec_sheet(VIBRATION, envelope=envelope)
    quantities = {(r.axis, r.quantity) for r in rows}
    for axis in AXES:
        for q in ("motion range", "acceleration", "actuator force"):
            assert (axis, q) in quantities
    assert {r.axis for r in rows if r.quantity == "velocity rms"} == {"x", "y", "z"}
    assert all(r.passed for r in rows)
    accel = {r.axis: r for r in rows if r.quantity == "acceleration"}
    assert accel["z"].required == pytest.approx(8.0 * 9.8)
    assert accel["roll"].required == 131.0


def test_envelope_rejects_missing_limits():
    import dataclasses

    from dynsim.errors import DynsimError

    with pytest.raises(DynsimError, match="envelope needs"):
        vibration_envelope(dataclasses.replace(VIBRATION, requirements=None))
    with pytest.raises(DynsimError, match="frequencies"):
        vibration_envelope(VIBRATION, frequencies=[-1.0])


def test_envelope_plot_draws_the_envelope_and_the_requirements(envelope):
    """Per axis: the amplitude in mm or deg, points coloured by regime, the required range
    as a level line and the required acceleration as A = a / ω²."""
    req = VIBRATION.requirements
    fig = plot_envelope(envelope, req)
    assert [ax.get_title() for ax in fig.axes] == list(AXES)
    for j, ax in enumerate(fig.axes):
        scale = 1e3 if j < 3 else 180.0 / np.pi
        curve, level, accel = ax.get_lines()
        np.testing.assert_allclose(curve.get_xdata(), envelope.frequencies)
        np.testing.assert_allclose(curve.get_ydata(), envelope.amplitude[j] * scale)
        assert list(level.get_ydata()) == pytest.approx([req.motion_range[j] * scale] * 2)
        a = (req.acceleration if j < 3 else req.angular_acceleration)[j % 3]
        np.testing.assert_allclose(accel.get_ydata(), a / envelope.omega**2 * scale)
        # the regime markers cover every frequency once, at the envelope's amplitude
        points = np.concatenate([c.get_offsets() for c in ax.collections])
        order = np.argsort(points[:, 0])
        np.testing.assert_allclose(points[order], np.c_[envelope.frequencies,
                                                        envelope.amplitude[j] * scale])
    bare = plot_envelope(envelope)
    assert all(len(ax.get_lines()) == 1 for ax in bare.axes)  # no requirements, no lines


def test_force_and_energy_plots_draw_the_series():
    t = np.linspace(0, 1, 5)
    closed, pinoc = np.arange(30.0).reshape(5, 6) * 1e3, np.ones((5, 6)) * 500.0
    fig = plot_actuator_forces(t, {"closed form": closed, "pinocchio": pinoc})
    assert len(fig.axes) == 6
    for i, ax in enumerate(fig.axes):
        a, b = ax.get_lines()
        np.testing.assert_allclose(a.get_xdata(), t)
        np.testing.assert_allclose(a.get_ydata(), closed[:, i] / 1e3)  # kN
        np.testing.assert_allclose(b.get_ydata(), pinoc[:, i] / 1e3)
        assert ax.get_title() == f"leg {i}"
    sim = simulate(VIBRATION, np.full(6, 1000.0), duration=0.01, dt=0.005)
    balance, residual = plot_energy(sim).axes
    energy = sim.kinetic + sim.potential
    de, work = balance.get_lines()
    np.testing.assert_allclose(de.get_ydata(), energy - energy[0])
    np.testing.assert_allclose(work.get_ydata(), sim.work - sim.loss)
    np.testing.assert_allclose(residual.get_lines()[0].get_ydata(), sim.energy_residual)


def test_cli_spec_json(capsys):
    code = main(["platform", "spec", "vibration_simulator", "--json"])
    rows = json.loads(capsys.readouterr().out)
    assert code == 0 and len(rows) == 21
    assert {"axis", "quantity", "required", "available", "pass"} <= set(rows[0])
    assert {r["axis"] for r in rows} == set(AXES)


def test_cli_envelope_writes_atomically(tmp_path, capsys):
    out = tmp_path / "env"
    code = main(["platform", "envelope", "vibration_simulator", "--out", str(out),
                 "--payload", "none"])
    assert code == 0
    assert {p.name for p in out.iterdir()} == {"envelope.png", "envelope.json", ".dynsim-output"}
    data = json.loads((out / "envelope.json").read_text())
    assert len(data["axes"]["yaw"]["amplitude"]) == 200
    assert "peak acceleration" in capsys.readouterr().out


def test_cli_bad_input_exits_2(tmp_path, capsys):
    assert main(["platform", "spec", "no_such_platform"]) == 2
    err = capsys.readouterr().err
    assert "unknown platform" in err and len(err.strip().splitlines()) == 1
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\n")
    assert main(["platform", "envelope", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()
