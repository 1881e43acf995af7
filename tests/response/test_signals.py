"""Input signals: the chug envelope, sine, chirp, CSV traces with units, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import InputError
from response.signals import Chirp, Chug, SineDwell, read_trace


def test_chug_envelope():
    c = Chug(frequency=40.0, amplitude=1e4, onset=0.1, ramp_cycles=3, hold=0.5, decay=0.2)
    t = np.arange(0.0, 2.0, 1e-5)
    u = c.torque(t)
    assert np.all(u[t < 0.1] == 0.0)
    ramp_end = 0.1 + 3 / 40
    assert np.abs(u[(t > 0.1) & (t < 0.1 + 1 / 40)]).max() < 0.34e4  # first cycle still ramping
    full = np.abs(u[(t > ramp_end) & (t < ramp_end + 0.5)]).max()
    assert full == pytest.approx(1e4, rel=1e-4)
    late = np.abs(u[(t > ramp_end + 0.5 + 0.4) & (t < ramp_end + 0.5 + 0.45)]).max()
    assert late == pytest.approx(1e4 * np.exp(-0.4 / 0.2), rel=0.05)


def test_sine_and_chirp():
    t = np.linspace(0, 1, 100001)
    s = SineDwell(10.0, 2.0, onset=0.5).torque(t)
    assert np.all(s[t < 0.5] == 0) and np.abs(s).max() == pytest.approx(2.0, rel=1e-6)
    expected = {"linear": lambda x: 5.0 + 45.0 * x, "log": lambda x: 5.0 * 10.0**x}
    for method, f in expected.items():
        c = Chirp(5.0, 50.0, 1.0, 1.0, method).torque(t)
        crossings = t[np.flatnonzero(np.diff(np.signbit(c)))][1:]  # skip the start at t = 0
        middle = 0.5 * (crossings[1:] + crossings[:-1])
        local = 0.5 / np.diff(crossings)  # half a period between zero crossings
        np.testing.assert_allclose(local, f(middle), rtol=0.02)


def test_csv_trace_with_units(tmp_path):
    path = tmp_path / "trace.csv"
    path.write_text("time [ms], torque [kN*m]\n0, 0\n10, 1.5\n20, -1.5\n")
    trace = read_trace(path)
    np.testing.assert_allclose(trace.time, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(trace.values, [0.0, 1500.0, -1500.0])
    assert trace.torque(np.array([0.005, 0.03]))[0] == pytest.approx(750.0)
    assert trace.torque(np.array([0.03]))[0] == 0.0


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("time, torque\n0,0\n1,1\n", "unit in brackets"),
        ("time [s], torque [kg]\n0,0\n1,1\n", "dimension"),
        ("time [s], torque [N*m]\n0,0\n", "at least two rows"),
        ("time [s], torque [N*m]\n0,0\n1,abc\n", "not a number"),
        ("time [s], torque [N*m]\n0,0\n1,nan\n2,0\n", "non-finite value on line 3"),
        ("time [s], torque [N*m]\n0,0\n2,1\n1,0\n", "increase strictly (line 4)"),
        ("time [s]\n0\n1\n", "2 columns"),
    ],
)
def test_bad_csv(tmp_path, text, fragment):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        read_trace(path)


@pytest.mark.parametrize(
    "kwargs", [{"frequency": 0.0}, {"decay": -1.0}, {"onset": float("nan")}, {"ramp_cycles": -1.0}]
)
def test_bad_chug(kwargs):
    with pytest.raises(InputError):
        Chug(**kwargs)
