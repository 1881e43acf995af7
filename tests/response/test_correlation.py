"""Measured modes paired with the model's (response/correlation.py), on synthetic surveys from the exact
bonded-annulus reference: of the model's own case, and of a test article damped more than the model."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from modal_model import InputError, load_case
from response.correlation import correlate
from response.measured import MeasuredChannel, MeasuredFRF
from response.survey import synthetic_survey

CASE = load_case("atlas-fire")
CHANNELS = ["accel:29", "accel:19", "accel:1", "angle:36", "accel:10"]


def test_a_survey_of_the_model_s_own_case_pairs_every_mode_one_to_one():
    survey = synthetic_survey(CASE, "prony", CHANNELS, band_hz=(5.0, 100.0))
    result = correlate(CASE, "prony", survey)
    assert [p[:2] for p in result.pairs] == [(k, k) for k in range(result.model_frequency_hz.size)]
    for _, _, mac, frequency, damping in result.pairs:
        assert mac > 0.9999 and abs(frequency) < 1e-4 and abs(damping) < 1e-3
    off = result.mac - np.diag(np.diag(result.mac))
    assert off.max() < 0.9  # the modes are told apart


def test_a_test_article_damped_more_than_the_model_shows_it_in_every_pair():
    """The article's vehicle damping ratio 0.035 against the model's 0.02: every paired mode measures more
    damping (by more than a third of the difference: the propellant's share dilutes it) at nearly the
    model's frequency, and the shapes still match."""
    article = CASE.with_section("damping", dataclasses.replace(CASE.damping, vehicle_ratio=0.035))
    survey = synthetic_survey(article, "prony", CHANNELS, band_hz=(5.0, 100.0))
    result = correlate(CASE, "prony", survey)
    for _, _, mac, frequency, damping in result.pairs:
        assert mac > 0.999 and abs(frequency) < 1e-3 and damping > 0.005


def test_a_channel_at_a_station_the_case_does_not_have():
    f = np.linspace(5.0, 100.0, 50)
    measured = MeasuredFRF(f, (MeasuredChannel("99", "accel", np.ones(50, dtype=complex)),))
    with pytest.raises(InputError, match="no station '99'"):
        correlate(CASE, "prony", measured)
