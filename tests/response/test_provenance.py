"""Every answer says what produced it: the launch temperature, the damping actually applied, the reduction
and the other settings, in report.md, summary.json, the time-history CSV and the FMU (its description and
its default file name)."""

from __future__ import annotations

import json

import fmpy

from fmu_build.builder import read_provenance
from tests.helpers import run


def test_a_cold_compare_records_its_temperature_everywhere(capsys, tmp_path):
    out = tmp_path / "cold"
    code, _, err = run(capsys, "compare", "atlas-fire", "--temperature=-20degC", "--no-sweep",
                       "--duration", "0.2 s", "--out", str(out))  # fmt: skip
    assert code == 0, err
    data = json.loads((out / "summary.json").read_text())
    prony = data["assumptions"]["prony"]["model"]
    assert abs(prony["law"]["temperature_k"] - 253.15) < 1e-9
    assert prony["damping"]["propellant"] == "the prony material's own loss"  # not the case's unused ratio
    assert "propellant_ratio" not in json.dumps(prony["damping"])
    assert prony["reduction"]["full_states"] == 704 and prony["states"] < 704
    assert "numerics" in data and data["numerics"]["native_threads"] == 1
    report = (out / "report.md").read_text()
    assert "prony at -20.0 °C" in report and "## What produced these numbers" in report
    lines = (out / "time_histories.csv").read_text(encoding="utf-8").splitlines()
    assert any(line.startswith("# prony:") and '"temperature_k": 253.1' in line for line in lines)


def test_an_fmu_built_cold_says_so_in_its_name_and_description(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    names = {}
    for temperature in ("-20 degC", "25 degC"):
        code, out, err = run(
            capsys, "fmu", "atlas-fire", "--assumption", "prony", "--temperature", temperature
        )
        assert code == 0, err
        names[temperature] = out.split()[1]
    assert names == {
        "-20 degC": "lvtorsion_atlas_fire_prony_T-20C.fmu",
        "25 degC": "lvtorsion_atlas_fire_prony_T+25C.fmu",
    }
    description = read_provenance(names["-20 degC"])
    assert description["law"]["temperature_k"] == 253.15 and description["law"]["temperature_c"] == -20.0
    assert "prony at -20.0 °C" in fmpy.read_model_description(names["-20 degC"]).description
    assert description["damping"]["propellant"] == "the prony material's own loss"
    assert description["reduction"]["full_states"] == 704


def test_fmu_info_reads_the_provenance_back(capsys, tmp_path):
    path = tmp_path / "r.fmu"
    code, _, err = run(capsys, "fmu", "atlas-fire", "--assumption", "rigid", "-o", str(path))
    assert code == 0, err
    code, out, err = run(capsys, "fmu", "--info", str(path))
    assert code == 0, err
    sentence, record = out.split("\n", 1)
    assert sentence == fmpy.read_model_description(str(path)).description
    data = json.loads(record)
    assert (
        data["assumption"] == "rigid"
        and data["backend"] == "pythonfmu"
        and "measured_error_relative" in data["reduction"]
    )
    (tmp_path / "not.fmu").write_text("no zip")
    for argv, fragment in (
        (["fmu", "--info", str(tmp_path / "not.fmu")], "not an FMU"),
        (["fmu", "--info", str(tmp_path / "missing.fmu")], "no such file"),
        (["fmu", "atlas-fire", "--info", str(path)], "give no CASE"),
        (["fmu", "atlas-fire"], "needs CASE and --assumption"),
    ):
        code, _, err = run(capsys, *argv)
        assert code == 2 and fragment in err and len(err.strip().splitlines()) == 1, err
