"""``lvtorsion analog``: its JSON contract, tables, figure and refusals."""

from __future__ import annotations

import json

import pytest

from tests.helpers import run


def test_json_keys_and_prony_branches(capsys):
    code, out, _ = run(capsys, "analog", "atlas-fire", "--assumption", "prony", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["assumption"] == "prony" and data["temperature_K"] == pytest.approx(298.15)
    station = data["stations"][0]
    assert {"station", "slice_inertia_kg_m2", "residual_inertia_kg_m2", "oscillators"} <= set(station)
    oscillator = station["oscillators"][0]
    keys = {"inertia_kg_m2", "stiffness_n_m_per_rad", "frequency_rad_s", "damping_n_m_s_per_rad"}
    assert keys | {"long_term_stiffness_n_m_per_rad", "branches"} <= set(oscillator)
    assert {"stiffness_n_m_per_rad", "time_s"} == set(oscillator["branches"][0])
    total = station["residual_inertia_kg_m2"] + sum(o["inertia_kg_m2"] for o in station["oscillators"])
    assert total == pytest.approx(station["slice_inertia_kg_m2"], rel=1e-9)


def test_tables_and_figure(tmp_path, capsys):
    csv, md, png = tmp_path / "a.csv", tmp_path / "a.md", tmp_path / "a.png"
    code, out, _ = run(capsys, "analog", "atlas-fire", "-o", str(csv), "--figure", str(png))
    assert code == 0 and png.stat().st_size > 10_000
    assert csv.read_text().splitlines()[0].startswith("station,part,inertia_kg_m2")
    assert "| 29 | mode 1 |" in out
    assert run(capsys, "analog", "atlas-fire", "-o", str(md))[0] == 0 and md.read_text().startswith(
        "| station"
    )


def test_a_grain_says_it_has_the_multi_station_form(capsys):
    code, out, _ = run(capsys, "analog", "atlas-fire", "--coupling-model", "continuum", "--json")
    data = json.loads(out)
    assert (
        code == 0
        and data["form"].startswith("craig-bampton")
        and data["stations"] == ["29", "36", "37", "38"]
    )
    assert len(data["modes"][0]["effective_inertia_kg_m2"]) == 4


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["-o", "table.xlsx"], "--output: the table is written as .csv or .md"),
        (["--coupling-model", "continuum", "--figure", "f.png"], "--figure: draws the slices' analog"),
        (["--assumption", "elastic", "--temperature", "-20 degC"], "--temperature"),
    ],
)
def test_refusals(tmp_path, capsys, argv, message):
    argv = [a if not a.endswith((".xlsx", ".png")) else str(tmp_path / a) for a in argv]
    code, _, err = run(capsys, "analog", "atlas-fire", *argv)
    assert code == 2 and message in err and not list(tmp_path.iterdir()), err
