"""Ports, FMI versions and truncation on the command line: what a user types, what comes back."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fmpy import read_model_description

from tests.helpers import run

PORTS = ["--input-port", "roll_control_torque=19", "--output-port", "gyro_rate=rate:19"]


def test_statespace_carries_the_ports(capsys, tmp_path):
    code, _, err = run(
        capsys, "statespace", "atlas-fire", "--assumption", "rigid", *PORTS, "--npz", str(tmp_path / "m.npz")
    )
    assert code == 0, err
    data = np.load(tmp_path / "m.npz", allow_pickle=False)
    assert list(data["input_names"]) == ["booster_torque", "roll_control_torque"]
    assert data["output_names"][-1] == "gyro_rate" and data["B"].shape[1] == 2 and data["D"].shape[1] == 2


def test_bode_from_a_port_input(capsys):
    code, out, err = run(
        capsys, "bode", "atlas-fire", *PORTS, "--input", "roll_control_torque", "--signal", "gyro_rate",
        "--points", "20",
    )  # fmt: skip
    assert code == 0, err
    assert out.startswith("gyro_rate per unit roll_control_torque [rad/s/(N·m)]"), out


def test_fmu_fmi3_with_ports_and_a_fixed_order(capsys, tmp_path):
    path = tmp_path / "p.fmu"
    code, out, err = run(
        capsys, "fmu", "atlas-fire", "--assumption", "elastic", "--backend", "native", "--fmi-version", "3",
        "--states", "50", *PORTS, "-o", str(path),
    )  # fmt: skip
    assert code == 0, err
    assert "FMI 3.0 Model Exchange and Co-Simulation" in out and "50 states" in out
    md = read_model_description(str(path))
    names = {v.name: v.causality for v in md.modelVariables}
    assert (
        md.fmiVersion == "3.0" and names["roll_control_torque"] == "input" and names["gyro_rate"] == "output"
    )


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["statespace", "atlas-fire", "--assumption", "rigid", "--input-port", "x=99"], "--input-port"),
        (
            ["statespace", "atlas-fire", "--assumption", "rigid", "--output-port", "g=spin:19"],
            "--output-port",
        ),
        (
            ["statespace", "atlas-fire", "--assumption", "rigid", "--output-port", "twist=angle:19"],
            "used twice",
        ),
        (["bode", "atlas-fire", "--input", "nope"], "--input"),
        (["fmu", "atlas-fire", "--assumption", "rigid", "--fmi-version", "3"], "--fmi-version"),
    ],
)
def test_bad_port_and_version_options_are_one_line(capsys, tmp_path, argv, fragment):
    code, _, err = run(capsys, *argv, *(["-o", str(tmp_path / "x.fmu")] if argv[0] == "fmu" else []))
    assert code == 2 and fragment in err and len(err.strip().splitlines()) == 1, err
    assert not list(tmp_path.iterdir())


def test_statespace_json_lists_both_inputs(capsys):
    code, out, err = run(capsys, "statespace", "atlas-fire", "--assumption", "rigid", *PORTS, "--json")
    assert code == 0, err
    assert "roll_control_torque" in json.dumps(json.loads(out))
