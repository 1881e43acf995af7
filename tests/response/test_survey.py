"""The synthetic survey: the exact reference's FRFs at named channels, with noise of the stated level, and
its CSV read back."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import InputError, load_case
from modal_model.models import full_torsion_model
from response.measured import read_measured
from response.survey import synthetic_survey, write_csv

CASE = load_case("atlas-fire")


def test_below_the_first_mode_every_station_rolls_with_the_whole_vehicle():
    """At 0.2 Hz, far below the first elastic mode, the acceleration per torque is 1/J of the whole vehicle
    (its stations' inertias and the propellant's, summed independently here) at every station, and the
    angle per torque -1/(ω² J): the rigid body, whatever the model."""
    inertia = sum(s.inertia for s in CASE.vehicle.stations) + sum(s.polar_inertia for s in CASE.system.slices)
    survey = synthetic_survey(
        CASE, "prony", ["accel:29", "accel:1", "angle:19"], band_hz=(0.2, 0.3), points=2
    )
    accel_29, accel_1, angle = (c.values[0] for c in survey.channels)
    w = 2 * np.pi * 0.2
    assert abs(accel_29 * inertia - 1) < 1e-3 and abs(accel_1 * inertia - 1) < 1e-3
    assert abs(angle * (-(w**2)) * inertia - 1) < 1e-3
    assert survey.input_station == "24"


def test_the_channels_differ_and_follow_the_model_in_the_band():
    """Two stations' accelerations differ by far more than the model's error (no mix-up), and the
    reference agrees with the full modal model at those ports over 5-60 Hz within 1e-6 (3e-11 observed:
    the modes the model truncates lie far above, their static part kept by its residual vector)."""
    channels = ["accel:29", "accel:1"]
    survey = synthetic_survey(CASE, "prony", channels, band_hz=(5.0, 60.0), points=20)
    a, b = (c.values for c in survey.channels)
    assert np.max(np.abs(a - b)) > 0.1 * np.max(np.abs(a))
    ported = CASE.with_ports((), [f"m_{n.replace(':', '_')}={n}" for n in channels])
    model = full_torsion_model(ported, "prony")
    ss = model.ss
    big_a, big_b, big_c, big_d = (np.asarray(x) for x in (ss.A, ss.B, ss.C, ss.D))
    names = list(model.output_units)
    eye = np.eye(big_a.shape[0])
    for channel, values in zip(channels, (a, b), strict=True):
        row = names.index(f"m_{channel.replace(':', '_')}")
        solves = [np.linalg.solve(2j * np.pi * f * eye - big_a, big_b[:, 0]) for f in survey.frequency_hz]
        ours = np.array([big_c[row] @ x + big_d[row, 0] for x in solves])
        assert np.max(np.abs(ours - values) / np.abs(values)) < 1e-6


def test_noise_of_the_stated_level_and_the_csv_round_trip(tmp_path):
    clean = synthetic_survey(CASE, "prony", ["accel:29"], points=400)
    noisy = synthetic_survey(CASE, "prony", ["accel:29"], points=400, noise=0.02, seed=5)
    difference = (noisy.channels[0].values - clean.channels[0].values) / np.abs(
        clean.channels[0].values
    ).max()
    assert abs(np.std(difference.real) * np.sqrt(2) / 0.02 - 1) < 0.15
    assert abs(np.std(difference.imag) * np.sqrt(2) / 0.02 - 1) < 0.15
    back = read_measured(write_csv(noisy, tmp_path / "survey.csv"))
    assert np.array_equal(back.frequency_hz, noisy.frequency_hz)
    assert np.array_equal(back.channels[0].values, noisy.channels[0].values)
    assert "noise 0.02" in noisy.source and "seed 5" in noisy.source


@pytest.mark.parametrize(
    ("assumption", "channels", "message"),
    [
        ("viscoelastic", ["accel:29"], "no material G"),
        ("elastic", ["accel:29"], "propellant damping .* per model mode"),
        ("prony", ["twist:29"], "expected <angle|rate|accel>:<station>"),
        ("prony", ["accel:99"], "99"),
    ],
)
def test_refusals(assumption, channels, message):
    with pytest.raises(InputError, match=message):
        synthetic_survey(CASE, assumption, channels, points=10)
