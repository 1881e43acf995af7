"""The chug sweep finds each output's worst case (issue 29, item 2): against a sweep 15 times finer than its
even grid, on the rigid atlas-fire model where the even grid alone missed the attachment acceleration's
worst case by 1.1 %; the band from the lightly damped poles only."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import load_case
from modal_model.models import ModelOptions, torsion_model
from modal_model.statespace.reduction import NONE
from response.signals import Chug
from response.sweep import LIGHTLY_DAMPED, _drifts, _transient_peaks, run_sweep, sweep_band

CASE = load_case("atlas-fire")
STEP = 5e-4
T = np.arange(0.0, 1.2 + 0.5 * STEP, STEP)  # the chug's hold ends at 0.6 s + ramp: its peaks are in


@pytest.fixture(scope="module")
def rigid():
    model = torsion_model(CASE, "rigid", ModelOptions(section_torques=True))
    band = sweep_band({"rigid": model})
    sweep = run_sweep({"rigid": model}, Chug(), duration=1.2, step=STEP, points=60, band=band)
    fine = np.linspace(*band, 900)
    return model, sweep, fine, _transient_peaks(model, Chug(), T, STEP, fine)


def test_worst_case_within_one_percent_of_a_fifteen_times_finer_sweep(rigid):
    model, sweep, _fine, reference = rigid
    checked = 0
    for k, output in enumerate(model.outputs):
        truth = reference[k].max()
        if _drifts(output) or truth == 0.0:
            continue
        found = sweep.worst_case("rigid", output.name)["peak"]
        assert found >= 0.99 * truth, (output.name, found, truth)
        assert found <= truth * (1 + 1e-2)  # a peak of the same runs: never above what a chug gives
        checked += 1
    assert checked > 50  # every load and motion output, the section torques included
    assert sweep.tolerance["rigid"] < 1e-2


def test_the_even_grid_alone_would_miss_it(rigid):
    """The test has teeth: the 60 even points alone fall short of the fine sweep's attachment
    acceleration by more than the tolerance."""
    model, sweep, _fine, reference = rigid
    k = list(model.output_units).index("attach_accel")
    even = sweep.on_even_grid("rigid", "attach_accel").max()
    assert even < 0.995 * reference[k].max()


def test_band_from_the_lightly_damped_poles_only():
    """The full prony model's nearly critically damped pairs (ζ 0.99 and more, at 0.3 Hz) set no band edge:
    the band is half its lowest to 1.15 times its sixth lightly damped pole, counted from A's eigenvalues
    here."""
    model = torsion_model(CASE, "prony", ModelOptions(reduction=NONE))
    lam = np.linalg.eigvals(np.asarray(model.ss.A))
    lam = lam[(lam.imag > 0) & (np.abs(lam) > 1e-6)]
    zeta = -lam.real / np.abs(lam)
    light = np.sort(np.abs(lam[zeta < LIGHTLY_DAMPED])) / (2 * np.pi)
    low, high = sweep_band({"prony": model})
    assert low == pytest.approx(0.5 * light[0], rel=1e-9)
    assert high == pytest.approx(1.15 * light[5], rel=1e-9)
    assert (zeta >= 0.99).any() and np.abs(lam[zeta >= 0.99]).min() / (2 * np.pi) < 0.5 * low
