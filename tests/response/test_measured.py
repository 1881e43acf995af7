"""Measured FRFs in: CSV and UFF 58 (written by pyuff) read to SI, H1 from time histories against a
torsional oscillator's closed-form FRF, and the refusals naming what is wrong."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from modal_model import InputError, load_case
from response.measured import MeasuredChannel, MeasuredFRF, h1_estimate, read_measured, write_uff


def _write(path, header, rows):
    path.write_text(
        "\n".join([",".join(header), *(",".join(repr(float(x)) for x in r) for r in rows)]) + "\n"
    )
    return path


def test_csv_in_any_units_reads_to_si(tmp_path):
    """re/im in mrad/s²/(kN·m), mag/phase in deg/(N·m) and degrees, the frequency in rad/s: hand-converted."""
    w = 2 * np.pi * np.array([5.0, 10.0, 20.0])
    path = _write(
        tmp_path / "frf.csv",
        ["frequency [rad/s]", "accel:29 re [mrad/s**2/(kN*m)]", "accel:29 im [mrad/s**2/(kN*m)]",
         "angle:19 mag [deg/(N*m)]", "angle:19 phase [deg]"],
        [[w[k], 1.0 + k, -2.0, 0.5 * (k + 1), 90.0] for k in range(3)],
    )  # fmt: skip
    measured = read_measured(path)
    assert np.allclose(measured.frequency_hz, [5.0, 10.0, 20.0], rtol=1e-14)
    accel, angle = measured.channels
    assert (accel.name, angle.name) == ("accel:29", "angle:19")
    assert np.allclose(accel.values, (np.array([1.0, 2.0, 3.0]) - 2.0j) * 1e-6, rtol=1e-14)
    assert np.allclose(angle.values, 1j * 0.5 * np.arange(1, 4) * np.pi / 180, rtol=1e-12)


@pytest.mark.parametrize(
    ("header", "rows", "message"),
    [
        (
            ["frequency [Hz]", "accel:29 re [rad/s/(N*m)]", "accel:29 im [rad/s/(N*m)]"],
            None,
            "is not a accel per torque",
        ),
        (["frequency [Hz]", "twist:29 re [rad/(N*m)]", "twist:29 im [rad/(N*m)]"], None, "quantity one of"),
        (["frequency [Hz]", "rate:29 re [Hz/(N*m)]", "rate:29 im [Hz/(N*m)]"], None, "Hz is cycles"),
        (["frequency [Hz]", "angle:29 re [rad/(N*m)]"], [[1, 0], [2, 0]], "give re and im, or mag and phase"),
        (["frequency [1/s]", "angle:29 re [rad/(N*m)]", "angle:29 im [rad/(N*m)]"], None, "column 1"),
        (["freq", "angle:29 re [rad/(N*m)]", "angle:29 im [rad/(N*m)]"], None, r"'frequency \[unit\]'"),
        (
            ["frequency [Hz]", "angle:29 re [rad/(N*m)]", "angle:29 im [rad/(N*m)]"],
            [[1, 0, 0], [1, 0, 0]],
            "increasing",
        ),
        (
            ["frequency [Hz]", "angle:29 re [rad/(N*m)]", "angle:29 im [rad/(N*m)]"],
            [[1, 0, 0], [2, np.nan, 0]],
            "row 3",
        ),
    ],
)
def test_bad_csv_names_the_column_or_row(tmp_path, header, rows, message):
    rows = rows or [[1.0, 0.1, 0.2], [2.0, 0.1, 0.2]]
    with pytest.raises(InputError, match=message):
        read_measured(_write(tmp_path / "bad.csv", header, rows))


def test_a_channel_at_a_station_the_case_does_not_have(tmp_path):
    header = ["frequency [Hz]", "angle:99 re [rad/(N*m)]", "angle:99 im [rad/(N*m)]"]
    path = _write(tmp_path / "frf.csv", header, [[1, 0, 0], [2, 0, 0]])
    stations = [s.name for s in load_case("atlas-fire").vehicle.stations]
    with pytest.raises(InputError, match="no station '99' in the case"):
        read_measured(path).check_stations(stations)


def test_uff58_written_by_pyuff_reads_back(tmp_path):
    """Two channels through pyuff's writer (ASCII data set 58, SI unit labels) and back, to the printed
    digits (1e-11)."""
    f = np.linspace(2.0, 200.0, 100)
    s = 2j * np.pi * f
    h = 1.0 / (25.0 * s**2 + 300.0 * s + 1e6)
    original = MeasuredFRF(f, (MeasuredChannel("29", "accel", s**2 * h), MeasuredChannel("19", "angle", h)))
    back = read_measured(write_uff(original, tmp_path / "survey.uff", "24"))
    assert back.input_station == "24" and [c.name for c in back.channels] == ["accel:29", "angle:19"]
    assert np.allclose(back.frequency_hz, f, rtol=1e-12)
    for a, b in zip(original.channels, back.channels, strict=True):
        assert np.abs(a.values - b.values).max() <= 1e-11 * np.abs(a.values).max()


def test_uff_without_unit_labels_is_si_and_says_so_and_a_translation_is_refused(tmp_path):
    import pyuff

    f = np.linspace(1.0, 10.0, 10)
    path = tmp_path / "bare.uff"
    common = dict(binary=0, func_type=4, rsp_node=29, ref_node=24, ref_dir=4, ordinate_spec_data_type=12,
                  orddenom_spec_data_type=13, data=np.ones(10, dtype=complex), x=f)  # fmt: skip
    pyuff.UFF(str(path)).write_sets(pyuff.prepare_58(rsp_dir=-4, **common), mode="add")
    pyuff.UFF(str(path)).write_sets(pyuff.prepare_58(rsp_dir=4, **{**common, "func_type": 6}), mode="add")
    measured = read_measured(path)
    assert np.array_equal(measured.channels[0].values, -np.ones(10)) and "read as SI" in measured.notes[1]
    assert measured.notes[0] == "not FRFs, not read: data sets 2 (type 58, function type 6)"
    translated = tmp_path / "translation.uff"
    pyuff.UFF(str(translated)).write_sets(pyuff.prepare_58(rsp_dir=1, **common), mode="add")
    with pytest.raises(InputError, match="must be rotations"):
        read_measured(translated)


def test_h1_recovers_a_torsional_oscillator_and_coherence_sees_the_noise():
    """J θ'' + c θ' + k θ = T driven by white random torque held over each sample (the exact ZOH
    discretization), the acceleration recorded with and without noise: H1 within 3 % of that sampled
    system's closed-form FRF C (e^{iωT} - Φ)⁻¹ Γ + D over 5-80 Hz (leakage at the 0.25 Hz resolution),
    unbiased by output noise, whose coherence drops below 1."""
    j, k, zeta = 2.0, 2.0 * (2 * np.pi * 30.0) ** 2, 0.05
    c = 2 * zeta * np.sqrt(k * j)
    fs, duration = 1000.0, 120.0
    t = np.arange(0.0, duration, 1 / fs)
    rng = np.random.default_rng(4)
    torque = rng.standard_normal(t.size) * 100.0
    system = signal.StateSpace(
        [[0.0, 1.0], [-k / j, -c / j]], [[0.0], [1 / j]], [[-k / j, -c / j]], [[1 / j]]
    )
    sampled = system.to_discrete(1 / fs, method="zoh")
    accel = signal.dlsim(sampled, torque)[1][:, 0]
    noisy = accel + 0.3 * accel.std() * rng.standard_normal(t.size)
    clean = h1_estimate(t, torque, {("accel", "29"): accel}, segment=4.0, band_hz=(5.0, 80.0))
    dirty = h1_estimate(t, torque, {("accel", "29"): noisy}, segment=4.0, band_hz=(5.0, 80.0))
    z = np.exp(2j * np.pi * clean.frequency_hz / fs)
    phi, gamma, rows, d = (np.asarray(x) for x in (sampled.A, sampled.B, sampled.C, sampled.D))
    exact = np.array([(rows @ np.linalg.solve(zk * np.eye(2) - phi, gamma) + d)[0, 0] for zk in z])
    for measured in (clean, dirty):
        error = np.abs(measured.channels[0].values - exact) / np.abs(exact).max()
        assert error.max() < 0.03, error.max()
    assert clean.channels[0].coherence.min() > 0.98 and dirty.channels[0].coherence.mean() < 0.95
    assert "H1" in clean.source


def test_comment_lines_are_the_file_s_description_and_a_band_keeps_its_frequencies(tmp_path):
    """``#`` lines anywhere are kept as the data's comments (in its record), not read as rows; within a
    band the channels keep the values at the frequencies inside it, ends included."""
    path = tmp_path / "frf.csv"
    path.write_text(
        "# test article 2, run 14\n# shaker at station 24\nfrequency [Hz],accel:29 re [rad/s**2/(N*m)],"
        "accel:29 im [rad/s**2/(N*m)]\n5,1,0\n# a note between rows\n10,2,1\n20,3,2\n"
    )
    measured = read_measured(path)
    assert measured.comments == ("test article 2, run 14", "shaker at station 24", "a note between rows")
    assert measured.record()["comments"][0] == "test article 2, run 14"
    inside = measured.within((10.0, 20.0))
    assert np.array_equal(inside.frequency_hz, [10.0, 20.0])
    assert np.array_equal(inside.channels[0].values, [2 + 1j, 3 + 2j])
    with pytest.raises(InputError, match="band: 30-40 Hz holds 0 of the data's frequencies"):
        measured.within((30.0, 40.0))
