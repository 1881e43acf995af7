"""``lvtorsion fmu --tunable``: one FMU with temperature as a parameter, and what it refuses."""

from __future__ import annotations

import pytest
from fmpy import read_model_description

from tests.helpers import run


def test_a_tunable_fmu_from_the_command_line(tmp_path, capsys, monkeypatch):
    """--temperature sets the start value; the printed line gives the range and the measured error."""
    from modal_model.statespace import parametric

    monkeypatch.setattr(parametric, "TRAINING", 3)  # the contract, not the accuracy (test_tunable)
    monkeypatch.setattr(parametric, "HELD_OUT", 2)
    out = tmp_path / "t.fmu"
    code, text, err = run(
        capsys,
        "fmu", "atlas-fire", "--assumption", "prony", "--backend", "native",
        "--tunable", "temperature=-10 degC..30 degC", "--temperature", "0 degC", "-o", str(out),
    )  # fmt: skip
    assert code == 0, err
    assert "parameter temperature: start 0 degC, -10 degC to 30 degC" in text and "2 held-out" in text
    parameter = next(v for v in read_model_description(str(out)).modelVariables if v.name == "temperature")
    assert float(parameter.start) == pytest.approx(273.15) and parameter.displayUnit == "degC"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--assumption", "elastic", "--tunable", "temperature=-40 degC..60 degC"],
            "not a parameter of the elastic",
        ),
        (["--tunable", "temperature=60 degC..-40 degC"], "min < max"),
        (
            ["--tunable", "temperature=-60 degC..60 degC"],
            "--tunable: temperature: -60.0 to 60.0 degC lies outside the WLF data",
        ),
        (["--tunable", "temperature=-40 degC..60 kg"], "--tunable"),
        (["--tunable", "stiffness=0.01..0.05"], "unknown parameter 'stiffness'"),
        (["--tunable", "propellant_damping_ratio=0.01..0.1"], "takes no propellant damping"),
        (["--tunable", "vehicle_damping_ratio=0.03..0.05"], "the case's 0.02, lies outside"),
        (["--tunable", "vehicle_damping_ratio=0.01..5 kg"], "--tunable vehicle_damping_ratio"),
        (["--tunable", "temperature=-40 degC..60 degC", "--tunable", "temperature=0 degC..1 degC"], "twice"),
        (["--tunable", "temperature=-40 degC..0 degC", "--states", "40"], "--states: does not apply"),
        (["--tunable", "temperature=-40 degC..0 degC"], "the case's 25 degC, lies outside"),
    ],
)
def test_tunable_refusals_write_nothing(tmp_path, capsys, argv, message):
    out = tmp_path / "t.fmu"
    assumption = [] if "--assumption" in argv else ["--assumption", "prony"]
    code, _, err = run(capsys, "fmu", "atlas-fire", *assumption, *argv, "-o", str(out))
    assert code == 2 and message in err and "Traceback" not in err, err
    assert list(tmp_path.iterdir()) == []
