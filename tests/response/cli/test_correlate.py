"""``lvtorsion correlate``: a synthetic survey file against the model, and what the command refuses."""

from __future__ import annotations

import csv
import json

import pytest

from modal_model import load_case
from response.survey import synthetic_survey, write_csv
from tests.helpers import run

CHANNELS = ["accel:29", "accel:19", "accel:1", "angle:36"]


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    survey = synthetic_survey(load_case("atlas-fire"), "prony", CHANNELS, band_hz=(5.0, 100.0), noise=0.005)
    return write_csv(survey, tmp_path_factory.mktemp("survey") / "survey.csv")


def test_the_table_the_json_and_the_figure(survey, tmp_path, capsys):
    figure = tmp_path / "mac.png"
    code, text, err = run(
        capsys, "correlate", "atlas-fire", "--measured", str(survey), "--figure", str(figure)
    )
    assert code == 0, err
    rows = [line for line in text.splitlines() if line.strip()[:1].isdigit()]
    assert len(rows) == 3 and all(float(r.split()[-1]) > 0.999 for r in rows)
    assert figure.stat().st_size > 20_000
    table = tmp_path / "pairs.csv"
    code, text, _ = run(
        capsys, "correlate", "atlas-fire", "--measured", str(survey), "--json", "--band", "5", "90",
        "-o", str(table),
    )  # fmt: skip
    data = json.loads(text)
    with table.open() as handle:
        written = list(csv.DictReader(handle))
    assert [float(r["model_hz"]) for r in written] == [p["model_hz"] for p in data["pairs"]]
    assert code == 0 and data["band_hz"] == [5.0, 90.0] and len(data["pairs"]) == 3
    assert all(abs(p["frequency_error"]) < 1e-3 and p["mac"] > 0.999 for p in data["pairs"])
    assert data["measured"]["channels"] == CHANNELS
    assert data["model"]["assumption"] == "prony" and "temperature_k" in json.dumps(data["model"]).lower()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--measured", "nothing.csv"], "no such file"),
        (["--band", "100", "5"], "LOW < HIGH"),
        (["--band", "5 Hz", "1 s"], "--band"),
        (["--figure", "mac.txt"], "a figure must end in"),
        (["-o", "pairs.txt"], "--output: the table is written as .csv or .md"),
    ],
)
def test_refusals(survey, capsys, tmp_path, argv, message):
    base = [] if "--measured" in argv else ["--measured", str(survey)]
    code, _, err = run(capsys, "correlate", "atlas-fire", *base, *argv)
    assert code == 2 and message in err and "Traceback" not in err, err
