"""``lvtorsion update``: a survey file of a held-out test article in, the JSON answer, the updated case file
and report.md out; refusals exit 2 and write nothing."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from modal_model import load_case
from modal_model.case import case_from_document
from response.survey import synthetic_survey, write_csv
from response.updating import parse_fit, trial_document
from tests.helpers import run

CASE_FILE = str(Path(__file__).parents[2] / "cases" / "surveyed_stage.toml")
FITS = ("propellant.prony.modulus_scale", "vehicle.springs[0].stiffness=1 MN*m/rad..20 MN*m/rad")


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    """The stage with a 1.3x stiffer grain and a 0.8x softer engine-motor joint, 1 % noise."""
    case = load_case(CASE_FILE)
    document = case.to_document()
    parameters = [parse_fit(f, case, document) for f in FITS]
    truth = [1.3, 0.8 * parameters[1].initial]
    held_out = case_from_document(case.name, case.source, trial_document(document, case, parameters, truth))
    data = synthetic_survey(held_out, "prony", ["accel:engine", "accel:payload"], band_hz=(5.0, 150.0),
                            points=100, noise=0.01, seed=3)  # fmt: skip
    path = write_csv(data, tmp_path_factory.mktemp("survey") / "survey.csv", ["grain x1.3, joint x0.8"])
    return path, truth


def test_the_json_the_case_file_and_the_report(survey, tmp_path, capsys):
    path, truth = survey
    output = tmp_path / "updated.toml"
    argv = ["update", CASE_FILE, "--measured", str(path), *(f"--fit={f}" for f in FITS), "-o", str(output)]
    code, text, err = run(capsys, *argv, "--json")
    assert code == 0, err
    data = json.loads(text)
    assert {"parameters", "cost", "identifiable"} <= set(data) and data["identifiable"] is True
    assert [p["path"] for p in data["parameters"]] == [f.split("=")[0] for f in FITS]
    for p, t in zip(data["parameters"], truth, strict=True):
        assert {"path", "value", "std", "initial"} <= set(p)
        assert abs(p["value"] - t) < 2 * p["std"]
    assert data["parameters"][1]["unit"] == "N*m/rad" and data["parameters"][1]["initial"] == 4e6
    assert "grain x1.3, joint x0.8" in data["measured"]["comments"]
    updated = load_case(output)
    assert updated.sections["vehicle"].springs[0].stiffness == pytest.approx(data["parameters"][1]["value"])
    report = (tmp_path / "updated-report" / "report.md").read_text()
    for heading in ("## Parameters", "## What the data determine", "## What the update did to the chug",
                    "## Conclusion"):  # fmt: skip
        assert heading in report
    assert (tmp_path / "updated-report" / "update_frf.png").stat().st_size > 20_000
    assert "The updated model: law prony, at 25 °C, vehicle damping ratio 0.02" in report
    # the table form, and an existing case file refused without --force
    code, _, err = run(capsys, *argv)
    assert code == 2 and "exists (use --force" in err
    code, text, err = run(capsys, *argv, "--force", "--band", "10", "120")
    assert code == 0, err
    table = [line.split() for line in text.splitlines() if line.startswith(("propellant", "vehicle"))]
    rows = {row[0]: row for row in table}
    assert np.isclose(float(rows["propellant.prony.modulus_scale"][1]), 1.0)
    low, high = (float(v) for v in re.search(r"frequencies, ([\d.]+)-([\d.]+) Hz", text).groups())
    assert 10 <= low < 11 and 119 < high <= 120  # the data's frequencies within --band


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--fit", "propellant.nothing"], "--fit: unknown field 'propellant.nothing'"),
        (["--fit", "propellant.density=1 m..2 m"], "--fit propellant.density: cannot read '1 m'"),
        (["--fit", "damping.vehicle_ratio", "-o", "x.txt"], "-o: the updated case is a .toml file"),
        (["--fit", "damping.vehicle_ratio", "--band", "10", "5"], "--band: LOW < HIGH"),
        (["--fit", "damping.vehicle_ratio", "--assumption", "viscoelastic"], "viscoelastic"),
    ],
)
def test_refusals_exit_2_and_write_nothing(survey, tmp_path, capsys, monkeypatch, extra, message):
    monkeypatch.chdir(tmp_path)
    path, _ = survey
    code, _, err = run(capsys, "update", CASE_FILE, "--measured", str(path), *extra)
    assert code == 2 and message in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_a_report_folder_not_made_by_lvtorsion_is_refused_before_the_fit(survey, tmp_path, capsys):
    path, _ = survey
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep")
    code, _, err = run(capsys, "update", CASE_FILE, "--measured", str(path), "--fit", "damping.vehicle_ratio",
                       "-o", str(tmp_path / "u.toml"), "--report", str(foreign))  # fmt: skip
    assert code == 2 and "--report:" in err and "not created by lvtorsion" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"] and (foreign / "notes.txt").exists()
