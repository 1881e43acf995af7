"""Quantities at the edges, and frequencies read by kind: pint takes the radian as dimensionless, so rad/s,
rpm and Hz are one dimension to it and differ by 2π. The references are the definitions (ω = 2π f, one
revolution per minute = 1/60 Hz), not the code's conversion."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from modal_model import InputError
from modal_model.units import hz_per, parse_quantity


@pytest.mark.parametrize(
    ("text", "hertz"),
    [
        ("40 Hz", 40.0),
        ("0.04 kHz", 40.0),
        ("251.32741228718345 rad/s", 40.0),
        ("2400 rpm", 40.0),
        ("2400 revolution/minute", 40.0),
        ("14400 deg/s", 40.0),
        ("40 cycle/s", 40.0),
        ("40 rps", 40.0),
    ],
)
def test_every_frequency_unit_converts_by_its_kind(text, hertz):
    assert parse_quantity(text, "Hz", "chug.frequency") == pytest.approx(hertz, rel=1e-14)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("40 1/s", "does not say whether it counts cycles or radians"),
        ("40 /s", "does not say whether it counts cycles or radians"),
        ("2400 1/min", "does not say whether it counts cycles or radians"),
        ("40 rad*Hz", "mixes cycles and angles"),
        ("40 rad**2/s", "write Hz, rad/s or rpm"),
        ("40 m", "expected 1 / [time]"),
        ("40", "must be a string with units"),
    ],
)
def test_a_frequency_unit_it_cannot_place_is_refused_naming_the_field(text, fragment):
    value = float(text) if text == "40" else text
    with pytest.raises(InputError, match=r"chug\.frequency") as caught:
        parse_quantity(value, "Hz", "chug.frequency")
    assert fragment in str(caught.value)


@given(st.floats(min_value=1e-3, max_value=1e5))
def test_angular_and_cyclic_spellings_of_one_frequency_agree(f):
    """The same frequency written in Hz, rad/s and rpm reads the same (the cached unit-only path and the full
    parse alike: the first call of a unit takes one, later calls the other)."""
    omega, rpm = 2.0 * math.pi * f, 60.0 * f
    for text in (f"{f!r} Hz", f"{omega!r} rad/s", f"{rpm!r} rpm", f"{f!r}Hz"):
        assert parse_quantity(text, "Hz", "f") == pytest.approx(f, rel=1e-12)


def test_a_frequency_target_in_rad_s_takes_hz_by_kind():
    assert parse_quantity("1 Hz", "rad/s", "f") == pytest.approx(2 * math.pi, rel=1e-15)
    assert hz_per("rad/s")[0] == pytest.approx(1 / (2 * math.pi), rel=1e-15)


def test_other_quantities_are_untouched():
    assert parse_quantity("1 in", "m", "x") == pytest.approx(0.0254, rel=1e-15)
    assert parse_quantity("2 rad", "rad", "x") == 2.0
