"""Every frequency input reads its unit by kind (issue 29, item 1): the chug frequency on the command line
and in a case file, compare's chirp and sweep band, bode's band, a dispersion's distribution and a CSV
header. 40 Hz written as rad/s or rpm is 40 Hz everywhere; "1/s" is refused everywhere, naming the field."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from modal_model.case import case_from_document
from response.study.variations import parse_variation
from tests.helpers import CHAIN, run

OMEGA_40 = f"{2 * math.pi * 40.0!r} rad/s"
SPELLINGS_OF_40_HZ = ["40 Hz", OMEGA_40, "2400 rpm"]


def _chain_document() -> dict:
    return tomllib.loads(Path(CHAIN).read_text())


@pytest.mark.parametrize("spelling", SPELLINGS_OF_40_HZ)
def test_chug_frequency_option(spelling):
    from response.cli import build_parser
    from response.cli.options import chug_options

    argv = ["compare", "--chug-frequency", spelling]
    args = build_parser(argv).parse_args(argv)
    assert chug_options(args)["frequency"] == pytest.approx(40.0, rel=1e-12)


@pytest.mark.parametrize("spelling", [OMEGA_40])
def test_compare_chug_frequency(capsys, tmp_path, spelling):
    code, out, err = run(
        capsys, "compare", CHAIN, "--out", str(tmp_path / "o"), "--no-sweep", "--duration", "0.05 s",
        "--chug-frequency", spelling,
    )  # fmt: skip
    assert code == 0, err
    data = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert data["input"]["frequency_hz"] == pytest.approx(40.0, rel=1e-12)
    assert "40 Hz" in out


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["compare", CHAIN, "--no-sweep", "--chug-frequency", "40 1/s"], "--chug-frequency"),
        (["compare", CHAIN, "--chirp", "10 1/s", "20 Hz"], "--chirp"),
        (["compare", CHAIN, "--sweep-band", "10 Hz", "60 1/s"], "--sweep-band"),
        (["bode", CHAIN, "--frequency-range", "1 1/s", "10 Hz", "--csv", "{tmp}/b.csv"], "--frequency-range"),
    ],
)
def test_a_bare_inverse_second_is_refused_at_every_flag(capsys, tmp_path, argv, flag):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv] + ["--out", str(tmp_path / "o")] * (
        argv[0] == "compare"
    )
    code, _, err = run(capsys, *argv)
    assert code == 2 and flag in err and "cycles or radians" in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o").exists() and not (tmp_path / "b.csv").exists()


def test_bode_band_in_rad_s(capsys, tmp_path):
    code, _, err = run(
        capsys, "bode", CHAIN, "--frequency-range", "10 rad/s", "100 rad/s", "--points", "3",
        "--csv", str(tmp_path / "b.csv"),
    )  # fmt: skip
    assert code == 0, err
    rows = [r for r in (tmp_path / "b.csv").read_text().splitlines() if not r.startswith("#")]
    assert rows[0].startswith("frequency [Hz]")
    frequencies = [float(r.split(",")[0]) for r in rows[1:]]
    np.testing.assert_allclose(frequencies[0], 10 / (2 * math.pi), rtol=1e-8)
    np.testing.assert_allclose(frequencies[-1], 100 / (2 * math.pi), rtol=1e-8)


@pytest.mark.parametrize("spelling", SPELLINGS_OF_40_HZ)
def test_case_file_chug_frequency(spelling):
    document = _chain_document() | {"chug": {"frequency": spelling}}
    case = case_from_document("chain", CHAIN, document)
    assert case.chug["frequency"] == pytest.approx(40.0, rel=1e-12)


def test_case_file_refuses_a_bare_inverse_second():
    from modal_model import InputError

    with pytest.raises(InputError, match=r"chug\.frequency.*cycles or radians"):
        case_from_document("chain", CHAIN, _chain_document() | {"chug": {"frequency": "40 1/s"}})


@pytest.mark.parametrize(
    ("text", "mean_hz", "second_hz"),
    [
        ("chug.frequency=normal(251.32741228718345 rad/s, 6.283185307179586 rad/s)", 40.0, 1.0),
        ("chug.frequency=normal(40 Hz, 6.283185307179586 rad/s)", 40.0, 1.0),
        ("chug.frequency=uniform(1800 rpm, 50 Hz)", 30.0, 50.0),
        ("chug.frequency=normal(2400 rpm, 60 rpm)", 40.0, 1.0),
    ],
)
def test_dispersion_distribution_in_any_frequency_unit(text, mean_hz, second_hz):
    """The sampled value is written into the case in the distribution's unit (samples.csv's column unit)
    and read back by kind; a second value in another unit is converted by kind too."""
    document = _chain_document()
    variation = parse_variation(text, document)
    scale = {"hertz": 1.0, "radian / second": 1 / (2 * math.pi), "revolutions_per_minute": 1 / 60}
    per = scale[variation.unit]
    assert variation.a * per == pytest.approx(mean_hz, rel=1e-12)
    assert variation.b * per == pytest.approx(second_hz, rel=1e-12)
    sample = dict(document)
    variation.write(sample, variation.a)
    case = case_from_document("chain", CHAIN, sample)
    assert case.chug["frequency"] == pytest.approx(mean_hz, rel=1e-12)


@pytest.mark.parametrize(
    "text", ["chug.frequency=normal(40 1/s, 1 Hz)", "chug.frequency=normal(40 Hz, 1 1/s)"]
)
def test_dispersion_refuses_a_bare_inverse_second(text):
    from modal_model import InputError

    with pytest.raises(InputError, match=r"--vary chug\.frequency.*cycles or radians"):
        parse_variation(text, _chain_document())


def test_csv_header_frequency_by_kind(tmp_path):
    """A Prony master curve with its frequency column in rad/s fits the same series as the one in Hz."""
    from modal_model.units import read_table

    f = np.array([1.0, 10.0, 100.0])
    for name, header, column in (("hz", "frequency [Hz]", f), ("w", "frequency [rad/s]", 2 * np.pi * f)):
        (tmp_path / f"{name}.csv").write_text(
            f"{header}, storage [Pa], loss [Pa]\n" + "\n".join(f"{float(c)!r},1e6,1e5" for c in column)
        )
    example = "frequency [Hz], storage [Pa], loss [Pa]"
    hz = read_table(tmp_path / "hz.csv", ("Hz", "Pa", "Pa"), "prony.master_curve", example)
    omega = read_table(tmp_path / "w.csv", ("Hz", "Pa", "Pa"), "prony.master_curve", example)
    np.testing.assert_allclose(omega, hz, rtol=1e-14)
