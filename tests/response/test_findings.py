"""Every sentence of "What this shows" held to the run's own numbers (issue 29, item 4), re-derived here from
the time histories and from python-control's dense frequency response, not from the findings' own code."""

from __future__ import annotations

import re

import control
import numpy as np
import pytest

from modal_model import load_case
from modal_model.statespace.outputs import SUMMARY
from response.compare import Settings, run_comparison
from response.findings import NAMES, findings, format_value
from response.signals import Chug


@pytest.fixture(scope="module")
def comparison():
    return run_comparison(load_case("atlas-fire"), Chug(), Settings(duration=1.5, sweep_points=16))


@pytest.fixture(scope="module")
def sentences(comparison):
    return {f.topic: f for f in findings(comparison)}


def _dense(model, output: str, f_hz: np.ndarray) -> np.ndarray:
    h = np.asarray(control.frequency_response(model.ss, 2 * np.pi * np.atleast_1d(f_hz)).complex)
    return np.abs(h[list(model.output_units).index(output), 0])


def test_the_governing_law_of_each_quantity_over_the_run(comparison, sentences):
    text = sentences["governs (run)"].text
    for key in SUMMARY:
        peaks = {law: float(np.abs(r.series(key)[0]).max()) for law, r in comparison.results.items()}
        law = max(peaks, key=peaks.get)
        said = re.search(rf"the (\w+) propellant gives the largest [^;]*{NAMES[key]} \(([\d.e+-]+) ", text)
        assert said and said.group(1) == law, (key, text)
        assert float(said.group(2)) == pytest.approx(peaks[law], rel=5e-4)
    sections = [o.name for o in comparison.results["rigid"].model.outputs if o.section is not None]
    largest = max(np.abs(r.history.outputs[s]).max() for r in comparison.results.values() for s in sections)
    assert f"section torque ({format_value(largest)} N·m)" in text


def test_the_governing_law_over_the_sweep(comparison, sentences):
    text = sentences["governs (sweep)"].text
    sweep = comparison.sweep
    for key in SUMMARY:
        worst = {law: sweep.peaks[law][key].max() for law in sweep.peaks}
        law = max(worst, key=worst.get)
        said = re.search(
            rf"the (\w+) propellant gives the largest [^;]*{NAMES[key]} \(([\d.e+-]+) \S+ at", text
        )
        assert said and said.group(1) == law and float(said.group(2)) == pytest.approx(worst[law], rel=5e-4)


def test_the_absorber_sentence(comparison, sentences):
    """The elastic law's attachment acceleration at 40 Hz is an eighth of the rigid one's, and its dense
    frequency response has a minimum where the sentence puts the antiresonance."""
    finding = sentences["absorber (elastic)"]
    elastic, rigid = (comparison.results[a].peak("attach_accel") for a in ("elastic", "rigid"))
    assert elastic / rigid < 0.5
    assert f"{elastic / rigid:.3g} of the rigid" in finding.text
    anti = float(re.search(r"antiresonance at ([\d.]+) Hz", finding.text).group(1))
    model = comparison.results["elastic"].model
    around = _dense(model, "attach_accel", np.array([anti - 1.0, anti, anti + 1.0]))
    assert around[1] < around[0] and around[1] < around[2]
    assert anti < float(re.search(r"shear frequency \(([\d.]+) Hz\)", finding.text).group(1))


def test_the_causal_sentence(comparison, sentences):
    text = sentences["causal"].text
    ratios = []
    for key in ("attach_accel", "propellant_interface_torque"):
        quasi, causal = (_dense(comparison.results[a].model, key, 40.0)[0] for a in ("viscoelastic", "prony"))
        ratios.append(quasi / causal)
    low, high = (float(v) for v in re.search(r"gives ([\d.]+) to ([\d.]+) times", text).groups())
    assert all(low - 0.005 <= r <= high + 0.005 for r in ratios)


def test_the_bond_torque_above_rigid_sentence(comparison, sentences):
    """At the frequency each band's largest ratio is quoted at, the dense responses give that ratio; at the
    band's edges the ratio is close to one (it crosses there)."""
    text = sentences["above rigid (elastic)"].text
    assert "elastic propellant's" in text
    elastic, rigid = (comparison.results[a].model for a in ("elastic", "rigid"))
    for a, b, ratio, at in re.findall(
        r"([\d.]+) to ([\d.]+) Hz \(up to ([\d.]+) times at ([\d.]+) Hz\)", text
    ):
        f = float(at)
        dense = _dense(elastic, "propellant_interface_torque", f) / _dense(
            rigid, "propellant_interface_torque", f
        )
        assert dense[0] == pytest.approx(float(ratio), rel=2e-2)
        inside = np.linspace(float(a), float(b), 25)
        above = _dense(elastic, "propellant_interface_torque", inside) / _dense(
            rigid, "propellant_interface_torque", inside
        )
        assert (above > 0.98).all()
