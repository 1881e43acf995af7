"""The worked examples run as a user would run them, and say what they claim."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import full_model

EXAMPLES = Path(__file__).parents[2] / "examples"


def test_transient_with_fmpy_first_order_hold_beats_the_held_input(tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "transient_fmpy.py"), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    errors = {
        m[0]: float(m[1]) for m in re.findall(r"(zero|first)-order\s+hold.*error\s+([\d.]+) %", done.stdout)
    }
    assert set(errors) == {"zero", "first"}, done.stdout
    # A 40 Hz chug at a 5 ms master step: the held input lags half a step; the ramp follows the signal.
    assert errors["first"] < 0.5 * errors["zero"], errors
    assert (tmp_path / "transient_fmpy.png").stat().st_size > 10_000


def _run(script: str, tmp_path) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def _load(script: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(script.removesuffix(".py"), EXAMPLES / script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


ROW = re.compile(
    r"^(\w+)\s+(yes|NO)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+) Hz, zeta ([\d.]+)", re.M
)


@pytest.mark.slow
def test_roll_autopilot_margins_depend_on_the_propellant(tmp_path):
    """Every assumption's loop is stable with the rigid-body phase margin it was designed for; the gain
    margin, set by the first torsion modes between actuator and gyro, differs with the propellant."""
    rows = {m[0]: m[1:] for m in ROW.findall(_run("roll_autopilot.py", tmp_path))}
    assert set(rows) == {"elastic", "viscoelastic", "prony", "rigid"}, rows
    for stable, pm, wgc, gm, wpc, *_ in rows.values():
        assert stable == "yes" and 50 < float(pm) < 70 and abs(float(wgc) - 2.0) < 0.2
        assert float(gm) > 6 and 20 < float(wpc) < 60
    assert abs(float(rows["elastic"][3]) - float(rows["rigid"][3])) > 1.0
    assert (tmp_path / "roll_autopilot.png").stat().st_size > 10_000


def test_roll_autopilot_gain_margin_is_where_the_loop_goes_unstable():
    """Nyquist against eigenvalues, independent of the margin routine: the autopilot's gain times the gain
    margin puts a closed-loop pole on the imaginary axis at the phase-crossover frequency (rigid propellant,
    python-control's interconnect and its state matrix)."""
    import control
    import numpy as np

    ex = _load("roll_autopilot.py")
    case = ex.load_case("atlas-fire").with_ports(*ex.PORTS)
    model = full_model(case, "rigid")
    controller = ex.autopilot(ex.rigid_inertia(model), 2.0)
    w = 2 * np.pi * np.geomspace(0.05, 200.0, 4000)
    gm, _, _, wpc, _, _ = control.stability_margins(control.frd(ex.loop(model, controller, w), w))
    for factor, unstable in ((0.98, False), (1.02, True)):
        scaled = control.ss(controller.A, controller.B * gm * factor, controller.C, controller.D)
        scaled = control.ss(scaled, inputs=controller.input_labels, outputs=controller.output_labels)
        closed = control.interconnect(
            [model.ss, scaled], inplist=["booster_torque"], outlist=["gyro_rate"], check_unused=False
        )
        poles = np.linalg.eigvals(np.asarray(closed.A))
        assert bool(np.any(poles.real > 0)) == unstable, factor
        crossing = poles[np.argmax(poles.real)]
        assert abs(abs(crossing.imag) / wpc - 1) < 0.02


def test_cosimulated_loop_equals_the_sampled_loop(tmp_path):
    """libcosim's two-FMU loop is python-control's discrete-time loop of the same two models to 1e-9; the
    1 ms exchange costs about a percent against the continuous loop (and not nothing)."""
    out = _run("cosim_roll_loop.py", tmp_path)
    rows = re.findall(r"^(\w+)\s+([\d.e+-]+)\s+([\d.e+-]+)\s+([\d.e+-]+)$", out, re.M)
    assert len(rows) == 3, out
    for _, peak, sampled, continuous in rows:
        assert float(peak) > 0 and float(sampled) < 1e-9 and 1e-4 < float(continuous) < 0.05
    assert (tmp_path / "torsion.fmu").is_file()


TABLE_ROW = re.compile(r"^\s*(-?\d+|elastic|rigid)\s+([\d.e+]+)\s+([\d.e+]+)$", re.M)


def test_the_scripting_notebook_tends_to_the_rigid_propellant_when_cold(tmp_path, monkeypatch, capsys):
    """examples/scripting.py, its cells run in order in this process as a notebook runs them, then its
    table and figure: one row per temperature and per bound. The glassy limit: a cold causal propellant is
    stiff, its peaks within 1 % of the rigid propellant's; a warm one's far from it."""
    monkeypatch.setattr(sys, "argv", ["scripting.py", "--out", str(tmp_path)])
    _load("scripting.py").main()
    rows = {m[0]: (float(m[1]), float(m[2])) for m in TABLE_ROW.findall(capsys.readouterr().out)}
    assert {"-40", "60", "elastic", "rigid"} <= set(rows), rows
    for k in (0, 1):
        assert abs(rows["-40"][k] / rows["rigid"][k] - 1) < 0.01, rows
        assert rows["60"][k] < 0.8 * rows["rigid"][k], rows
    assert (tmp_path / "scripting.png").stat().st_size > 10_000
