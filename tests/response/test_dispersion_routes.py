"""The study's routes: the reduced route against the exact one on every sample of a 120-sample study, the
built-in check and its tolerance, and the options a study refuses."""

from __future__ import annotations

import json

import pytest

from response.cli import main
from response.study.dispersion_report import EXACT_TRANSIENT, REDUCED_TRANSIENT

README_VARY = [
    "--vary", "propellant.shear_modulus=uniform(150 psi, 250 psi)",
    "--vary", "propellant.temperature=normal(25 degC, 10 K)",
    "--vary", "damping.vehicle_ratio=uniform(0.01, 0.03)",
    "--vary", "chug.frequency=normal(40 Hz, 2 Hz)",
    "--vary", "vehicle.stiffness_scale=lognormal(1, 1.05)",
]  # fmt: skip
#: The Atlas models with two shear modes per slice (prony 224 states, its exact route 25 ms a sample): a
#: 120-sample study on both routes in seconds.
SMALL = ["--propellant-modes", "2", "--duration", "0.5 s"]
SMALL_PRONY = ["--assumption", "prony", *SMALL]


def _samples(out):
    return [s for part in sorted((out / "parts").glob("batch-*.json")) for s in json.loads(part.read_text())]


@pytest.mark.slow
def test_reduced_equals_exact_on_every_sample_of_a_120_sample_study(tmp_path, capsys):
    """Every sample of every law run on both routes (`--check 120`); each sample's every peak compared
    here, from the saved parts, not through the study's own summary."""
    out = tmp_path / "d"
    argv = ["dispersion", "atlas-fire", "--out", str(out), "--samples", "120", "--check", "120"]
    code = main([*argv, *SMALL, "--scheduler", "synchronous", "--seed", "4", *README_VARY])
    assert code == 0, capsys.readouterr().err
    samples = _samples(out)
    assert [s["index"] for s in samples] == list(range(120))
    worst = 0.0
    for s in samples:
        assert s["peaks"].keys() == s["exact"].keys() == {"elastic", "viscoelastic", "prony", "rigid"}
        for assumption, exact in s["exact"].items():
            reduced = s["peaks"][assumption]
            assert reduced.keys() == exact.keys()
            for output, value in exact.items():
                if value == 0.0:  # what a rigid propellant does not do: nothing on either route
                    assert reduced[output] == 0.0, (assumption, output)
                else:
                    worst = max(worst, abs(reduced[output] - value) / value)
        assert s["states"]["prony"] < 224 / 3
    assert 0 < worst <= 1e-4
    check = json.loads((out / "summary.json").read_text())["route"]["check"]
    assert check["largest_relative_peak_difference"]["value"] == worst and check["within_tolerance"]
    assert "within the tolerance 0.0001" in (out / "report.md").read_text()


def test_above_the_tolerance_the_study_says_so_and_exits_1(tmp_path, capsys):
    out = tmp_path / "t"
    argv = ["dispersion", "atlas-fire", "--out", str(out), "--samples", "3", "--tolerance", "1e-12"]
    code = main([*argv, *SMALL_PRONY, "--scheduler", "synchronous", *README_VARY])
    err = capsys.readouterr().err
    assert code == 1 and "above --tolerance 1e-12" in err and "--exact" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["route"]["check"]["within_tolerance"] is False
    assert "**above** the tolerance" in (out / "report.md").read_text()


def test_the_exact_route_checks_nothing_and_runs_the_full_model(tmp_path):
    out = tmp_path / "e"
    code = main(["dispersion", "atlas-fire", "--out", str(out), "--samples", "2", "--exact", *SMALL_PRONY,
                 "--scheduler", "synchronous"])  # fmt: skip
    assert code == 0
    route = json.loads((out / "summary.json").read_text())["route"]
    assert route["name"] == "exact" and "check" not in route
    assert route["models"]["prony"] == {
        "method": "exact (full modal model)",
        "states_min": 224,
        "states_max": 224,
        "transient": EXACT_TRANSIENT,
    }
    assert all(s["exact"] is None for s in _samples(out))


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--check", "-1"], "--check: must be an integer >= 0"),
        (["--check", "9"], "--check: at most the number of samples (3)"),
        (["--tolerance", "0"], "--tolerance: must be a relative difference in (0, 1)"),
        (["--tolerance", "2"], "--tolerance: must be a relative difference in (0, 1)"),
        (["--exact", "--check", "2"], "--check: compares the reduced route"),
        (["--exact", "--tolerance", "1e-3"], "--tolerance: bounds the --check samples' difference"),
        (["--check", "0", "--tolerance", "1e-3"], "--tolerance: bounds the --check samples' difference"),
        (["--reduce", "1e-3"], "--reduce: a study reduces each sample by its own route"),
        (["--states", "20"], "--states: a study reduces each sample by its own route"),
        (["--reduce-method", "matchdc"], "--reduce-method: a study reduces"),
        (["--reduce-bandwidth", "500 Hz"], "--reduce-bandwidth: a study reduces"),
        (["--resume"], "holds no saved study"),
    ],
)
def test_bad_route_options_exit_2_in_one_line_and_write_nothing(tmp_path, capsys, argv, fragment):
    out = tmp_path / "bad"
    code = main(["dispersion", "tests/cases/chain.toml", "--out", str(out), "--samples", "3",
                 "--scheduler", "synchronous", *argv])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and fragment in err, err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_reduced_model_not_certified_passive_runs_exact(tmp_path, monkeypatch):
    """The reduced route's fallback: where the energy certificate fails, the sample runs the full model (its
    224 states), and its peaks are the exact route's."""
    import collections

    import modal_model.statespace.projection
    import response.study.samples

    argv = ["dispersion", "atlas-fire", "--samples", "1", *SMALL_PRONY, "--scheduler", "synchronous"]
    assert main([*argv, "--out", str(tmp_path / "r"), "--check", "1"]) == 0
    monkeypatch.setattr(modal_model.statespace.projection, "certify_passive", lambda gram, h_r: False)
    # not the first run's models
    monkeypatch.setattr(response.study.samples, "_MODELS", collections.OrderedDict())
    assert main([*argv, "--out", str(tmp_path / "f"), "--check", "1"]) == 0
    (reduced,), (fallback,) = _samples(tmp_path / "r"), _samples(tmp_path / "f")
    assert reduced["states"]["prony"] < 224 / 3 and fallback["states"]["prony"] == 224
    assert fallback["peaks"] == fallback["exact"] != reduced["peaks"]
    assert (reduced["fell_back"], fallback["fell_back"]) == ([], ["prony"])
    models = {name: json.loads((tmp_path / name / "summary.json").read_text())["route"]["models"]["prony"]
              for name in "rf"}  # fmt: skip
    assert (models["r"]["fell_back_to_exact"], models["f"]["fell_back_to_exact"]) == ([], [0])
    assert models["r"]["transient"] == REDUCED_TRANSIENT and "certified" in models["r"]["passivity"]
    assert "prony: 1 sample ran the full model instead" in (tmp_path / "f" / "report.md").read_text()
    assert "ran the full model instead" not in (tmp_path / "r" / "report.md").read_text()
