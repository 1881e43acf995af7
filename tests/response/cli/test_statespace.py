"""``lvtorsion statespace`` and ``lvtorsion bode``."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from scipy import io

from modal_model import load_case
from response.cli import main
from tests.helpers import run


def test_npz_and_mat_export(capsys, tmp_path):
    npz, mat = tmp_path / "m.npz", tmp_path / "m.mat"
    code, out, _ = run(
        capsys,
        "statespace",
        "atlas-fire",
        "--assumption",
        "viscoelastic",
        "--npz",
        str(npz),
        "--mat",
        str(mat),
        "--json",
    )
    assert code == 0
    summary = json.loads(out)
    with np.load(npz, allow_pickle=False) as data:
        assert data["A"].shape == (summary["states"], summary["states"])
        assert data["B"].shape == (summary["states"], 1)
        assert list(data["input_names"]) == ["booster_torque"] and list(data["input_units"]) == ["N·m"]
        assert list(data["output_names"])[:3] == ["attach_angle", "attach_rate", "attach_accel"]
        assert data["state_names"][0] == "mode0_x"
        a = data["A"]
    assert np.array_equal(io.loadmat(mat)["A"], a)
    assert summary["poles"][0]["note"].startswith("rigid roll")
    assert all(p["damping_ratio"] > 0 for p in summary["poles"][1:])


def test_undamped_summary(capsys):
    code, out, _ = run(
        capsys, "statespace", "disc-shaft-neoprene", "--assumption", "elastic", "--undamped", "--json"
    )
    assert code == 0
    doc = json.loads(out)
    assert all(abs(p["damping_ratio"]) < 1e-9 for p in doc["poles"][1:])
    assert doc["inputs"] == {"shaker_torque": "N·m"}


def test_bode_figure_and_csv(capsys, tmp_path):
    png, table = tmp_path / "bode.png", tmp_path / "bode.csv"
    code, _, _ = run(
        capsys,
        "bode",
        "atlas-fire",
        "--signal",
        "propellant_twist_36",
        "-o",
        str(png),
        "--csv",
        str(table),
        "--points",
        "60",
    )
    assert code == 0 and png.read_bytes()[:4] == b"\x89PNG"
    with table.open(encoding="utf-8") as handle:
        lines = handle.read().splitlines()
    provenance = [line for line in lines if line.startswith("#")]
    assert provenance[0].startswith("# lvtorsion bode atlas-fire") and any(
        '"reduction"' in p for p in provenance
    )
    rows = list(csv.reader(line for line in lines if not line.startswith("#")))
    assert rows[0][0] == "frequency [Hz]" and "rigid.magnitude [rad/(N·m)]" in rows[0] and len(rows) == 61
    rigid = rows[0].index("rigid.magnitude [rad/(N·m)]")
    assert all(float(r[rigid]) == 0.0 for r in rows[1:])  # a rigid propellant does not twist


def test_bode_text_for_a_case_without_viscoelastic_data(capsys):
    code, out, _ = run(capsys, "bode", "disc-shaft-steel", "--points", "30")
    assert code == 0 and "elastic" in out and "viscoelastic" not in out


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["bode", "atlas-fire", "--signal", "nose_angle"], "unknown output 'nose_angle'"),
        (["bode", "atlas-fire", "--signal", "propellant_twist"], "propellant_twist_29"),  # says what exists
        (["statespace", "atlas-fire", "--assumption", "rigid", "--vehicle-modes", "41"], "[1, 40]"),
        (
            ["statespace", "atlas-fire", "--assumption", "rigid", "--npz", "/nonexistent/dir/m.npz"],
            "does not exist",
        ),
    ],
)
def test_bad_input_exit_2(capsys, argv, fragment):
    code, _out, err = run(capsys, *argv)
    assert code == 2 and fragment in err and "Traceback" not in err


def test_bad_damping_in_case_exits_2(capsys, tmp_path):
    from importlib import resources

    text = (resources.files("modal_model.case") / "builtin" / "atlas-fire.toml").read_text()
    path = tmp_path / "bad.toml"
    path.write_text(text.replace("vehicle_ratio    = 0.02", "vehicle_ratio    = -0.02"))
    code, _, err = run(capsys, "statespace", str(path), "--assumption", "elastic")
    assert code == 2 and "damping.vehicle_ratio" in err


@pytest.mark.parametrize(
    "argv",
    [
        ["statespace", "atlas-fire", "--assumption", "rigid", "--states", "0"],
        ["fmu", "atlas-fire", "--assumption", "plastic"],
        ["statespace", "atlas-fire", "--assumption", "rigid", "--basis", "plastic"],
        ["statespace", "disc-shaft-neoprene", "--assumption", "elastic", "--propellant-modes", "0"],
        ["bode", "atlas-fire", "--vehicle-modes", "-1"],
    ],
)
def test_bad_options_exit_2(argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["fmu", "disc-shaft-steel", "--assumption", "viscoelastic"], "viscoelastic needs"),
        (["fmu", "atlas-fire", "--assumption", "rigid", "-o", "/nonexistent/dir/x.fmu"], "does not exist"),
        (["fmu", "atlas-fire", "--assumption", "rigid", "-o", "model.zip"], "end in .fmu"),
    ],
)
def test_fmu_build_bad_input_exits_2(capsys, tmp_path, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    code, _out, err = run(capsys, *argv)
    assert code == 2 and fragment in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("command", "extra"),
    [
        ("statespace", ["--assumption", "elastic", "--json"]),
        ("bode", ["--points", "20"]),
        ("fmu", ["--assumption", "elastic"]),
    ],
)
def test_every_model_command_takes_the_basis_and_mode_counts(capsys, tmp_path, monkeypatch, command, extra):
    monkeypatch.chdir(tmp_path)
    argv = [command, "atlas-fire", *extra, "--basis", "free-free", "--propellant-modes", "5"]
    code, out, err = run(capsys, *argv, "--vehicle-modes", "30")
    assert code == 0, err
    if command == "statespace":
        doc = json.loads(out)
        assert doc["model"]["basis"] == "free-free" and doc["model"]["propellant_modes"] == 5
        assert doc["model"]["full_states"] == 2 * (30 + 4 * 5 - 4)  # four bond constraints
        assert doc["states"] == doc["model"]["reduction"]["states"] < doc["model"]["full_states"]


def test_json_into_a_closed_pipe_ends_quietly(tmp_path):
    """`lvtorsion ... --json | head -1`: no BrokenPipe traceback, exit 0."""
    import subprocess
    import sys

    command = f"{sys.executable} -m response.cli statespace atlas-fire --assumption elastic --json | head -1"
    done = subprocess.run(command, shell=True, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "{" and "Traceback" not in done.stderr


def test_tunable_temperature_model_writes_its_affine_matrices(tmp_path, capsys, monkeypatch):
    from modal_model.statespace import parametric

    monkeypatch.setattr(parametric, "TRAINING", 5)  # the contract, not the accuracy (test_parametric)
    monkeypatch.setattr(parametric, "HELD_OUT", 2)
    out = tmp_path / "tm.npz"
    code, text, _ = run(
        capsys,
        "statespace", "atlas-fire", "--assumption", "prony",
        "--tunable", "temperature=-40 degC..60 degC", "--npz", str(out), "--json",
    )  # fmt: skip
    data = json.loads(text)
    temperature = data["parameters"]["temperature"]
    assert code == 0 and [temperature["min"], temperature["max"]] == pytest.approx([233.15, 333.15])
    assert data["max_measured_error_relative"] < 1e-2
    assert data["training_points"] == 5 and data["held_out"] == 2
    with np.load(out) as arrays:
        n, outputs = data["states"], arrays["C"].shape[0]
        assert arrays["A_constant"].shape == (n, n) and arrays["A_terms"].shape == (1, n, n)
        assert arrays["C_terms"].shape == (1, outputs, n) and list(arrays["parameter_names"]) == [
            "temperature"
        ]
        # A at the start value (the case's 25 degC) is the constant plus the term times 1/a_T there
        shift = 1.0 / load_case("atlas-fire").materials.prony.wlf.shift(298.15)
        a = arrays["A_constant"] + shift * arrays["A_terms"][0]
        assert np.abs(a - arrays["A"]).max() <= 1e-12 * np.abs(arrays["A"]).max()


def test_tunable_refusals(capsys):
    for argv, message in [
        (["--tunable", "damping=0.01..0.05"], "unknown parameter 'damping'"),
        (["--tunable", "temperature=-40 degC"], "temperature=LOW..HIGH"),
        (["--tunable", "temperature=-40 degC..60 degC", "--reduce", "1e-4"], "--reduce: does not apply"),
    ]:
        code, _, err = run(capsys, "statespace", "atlas-fire", "--assumption", "prony", *argv)
        assert code == 2 and message in err, err


def test_the_reduction_band_is_an_option_and_in_the_record(capsys):
    """--reduce-bandwidth in any frequency unit (Hz and rad/s read by kind), said in the JSON record with
    the error inside and above it; refused where nothing is reduced or the unit is ambiguous."""
    assert (
        main(["statespace", "atlas-fire", "--assumption", "rigid", "--json", "--reduce-bandwidth", "500 Hz"])
        == 0
    )
    record = json.loads(capsys.readouterr().out)["model"]["reduction"]
    assert record["bandwidth_hz"] == pytest.approx(500.0) and record["bandwidth_rad_s"] == pytest.approx(
        1000 * np.pi
    )
    assert (
        record["max_measured_error_relative"] <= 1e-6 and "max_measured_error_above_band_relative" in record
    )
    for extra, fragment in (
        (["--reduce-bandwidth", "50 1/s"], "cycles or radians"),
        (["--reduce", "none", "--reduce-bandwidth", "auto"], "does not apply with --reduce none"),
    ):
        assert main(["statespace", "atlas-fire", "--assumption", "rigid", *extra]) == 2
        assert fragment in capsys.readouterr().err
