"""The ``lvtorsion propellant`` command: table, JSON contract, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from response.cli import main
from tests.helpers import run


def test_console_script_runs():
    """The installed entry point works end to end (one subprocess; the rest run in-process)."""
    proc = subprocess.run(
        [sys.executable, "-m", "response.cli", "propellant", "atlas-fire", "--propellant-modes", "3"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "omega [rad/s]" in proc.stdout and "I_F [kg·m²]" in proc.stdout


def test_json_contract(capsys):
    code, out, _ = run(
        capsys,
        "propellant",
        "atlas-fire",
        "--propellant-modes",
        "4",
        "--assumption",
        "viscoelastic",
        "--json",
    )
    assert code == 0
    doc = json.loads(out)
    assert (
        doc["case"] == "atlas-fire" and doc["boundary"] == "free-free" and doc["assumption"] == "viscoelastic"
    )
    assert [m["index"] for m in doc["modes"]] == [0, 1, 2, 3]
    keys = {
        "index",
        "lambda_per_m",
        "omega_rad_s",
        "omega_elastic_rad_s",
        "frequency_hz",
        "generalized_inertia_kg_m2",
    }
    assert all(set(m) == keys for m in doc["modes"])
    first = doc["modes"][1]
    assert first["omega_rad_s"] > first["omega_elastic_rad_s"]  # the storage modulus stiffens
    assert first["frequency_hz"] == pytest.approx(first["omega_rad_s"] / (2 * 3.141592653589793))


@pytest.mark.parametrize("boundary", ["free-free", "free-pinned", "pinned-free"])
def test_table_for_every_boundary(capsys, boundary):
    code, out, _ = run(
        capsys, "propellant", "disc-shaft-steel", "--boundary", boundary, "--propellant-modes", "3"
    )
    assert code == 0 and boundary in out


def test_asymptotic_method(capsys):
    code, out, _ = run(capsys, "propellant", "atlas-fire", "--method", "asymptotic", "--json")
    assert code == 0 and json.loads(out)["method"] == "asymptotic"


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["propellant", "no-such-case"], "no built-in case"),
        (["propellant", "disc-shaft-neoprene", "--assumption", "viscoelastic"], "[propellant.viscoelastic]"),
        (
            ["propellant", "atlas-fire", "--method", "asymptotic", "--boundary", "pinned-free"],
            "free-free only",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert fragment in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize(
    "argv",
    [
        ["propellant", "atlas-fire", "--propellant-modes", "0"],
        ["propellant", "atlas-fire", "--propellant-modes", "x"],
        ["propellant", "atlas-fire", "--boundary", "clamped"],
        ["propellant", "atlas-fire", "--assumption", "plastic"],
    ],
)
def test_bad_options_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert "Traceback" not in capsys.readouterr().err


def test_bad_case_file_exits_2(capsys, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[propellant]\nouter_radius = "1 m"\n')
    code, _, err = run(capsys, "propellant", str(path))
    assert code == 2 and "propellant.density: missing" in err


def test_deprecated_names_still_act_and_say_so(capsys):
    code, out, err = run(
        capsys, "propellant", "atlas-fire", "--modes", "3", "--model", "viscoelastic", "--json"
    )
    assert (
        code == 0 and len(json.loads(out)["modes"]) == 3 and json.loads(out)["assumption"] == "viscoelastic"
    )
    assert "--modes is deprecated, use --propellant-modes" in err and "--model is deprecated" in err
    code, _, err = run(capsys, "propellant", "atlas-fire", "--modes", "3", "--propellant-modes", "4")
    assert code == 2 and "--modes" in err and "give one" in err
