"""``lvtorsion system`` and ``lvtorsion modes``: contracts, figures, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from response.cli import main
from tests.helpers import run


def test_system_json_contract(capsys):
    code, out, _ = run(capsys, "system", "atlas-fire", "--assumption", "rigid", "--json", "--count", "7")
    assert code == 0
    doc = json.loads(out)
    assert doc["case"] == "atlas-fire" and doc["assumption"] == "rigid" and doc["method"] == "rigid"
    modes = doc["modes"]
    assert len(modes) == 7 and modes[0]["rigid_body"] is True and not any(m["rigid_body"] for m in modes[1:])
    assert all({"index", "omega_rad_s", "frequency_hz", "rigid_body"} <= set(m) for m in modes)
    omega = [m["omega_rad_s"] for m in modes]
    assert omega == sorted(omega)


@pytest.mark.parametrize(
    ("method", "basis"),
    [
        ("primal", "fixed-interface"),
        ("primal", "free-free"),
        ("lagrange", "free-free"),
        ("fe", "fixed-interface"),
    ],
)
def test_system_methods_agree(capsys, method, basis):
    code, out, _ = run(
        capsys,
        "system",
        "atlas-fire",
        "--assumption",
        "elastic",
        "--method",
        method,
        "--basis",
        basis,
        "--propellant-modes",
        "10",
        "--json",
    )
    assert code == 0
    first = json.loads(out)["modes"][1]["omega_rad_s"]
    assert first == pytest.approx(225.5, rel=0.02)


def test_lagrange_needs_the_free_free_basis(capsys):
    code, _out, err = run(capsys, "system", "atlas-fire", "--assumption", "elastic", "--method", "lagrange")
    assert code == 2 and "use basis free-free" in err


def test_stress_constraint_prints_a_warning(capsys):
    code, _out, err = run(
        capsys,
        "system",
        "atlas-fire",
        "--assumption",
        "elastic",
        "--propellant-modes",
        "5",
        "--basis",
        "free-free",
        "--stress-constraint",
    )
    assert code == 0 and "warning" in err and "pins the vehicle" in err


def test_modes_figure(capsys, tmp_path):
    target = tmp_path / "modes.png"
    code, _out, _ = run(capsys, "modes", "disc-shaft-neoprene", "--assumption", "elastic", "-o", str(target))
    assert code == 0 and target.stat().st_size > 10_000
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert list(tmp_path.iterdir()) == [target]  # no temporary file left behind


CASE_HEAD = """
[propellant]
outer_radius = "0.4 m"
inner_radius = "0.1 m"
length = "1 m"
density = "1700 kg/m^3"
shear_modulus = "1.4 MPa"
"""


@pytest.mark.parametrize(
    ("body", "fragment"),
    [
        (
            '[vehicle]\nstations = [{ name = "a", x = "0 m", inertia = "5 kg*m^2" }]\n'
            'springs = [{ between = ["a", "b"], stiffness = "1 N*m/rad" }]\n',
            "unknown station 'b'",
        ),
        (
            '[vehicle]\nstations = [{ name = "a", x = "0 m", inertia = "5 kg*m^2" },'
            '{ name = "b", x = "1 m", inertia = "5 kg*m^2" }]\n',
            "disconnected",
        ),
        ('[vehicle]\nstations = [{ name = "a", x = "0 m", inertia = "-5 kg*m^2" }]\n', "must be > 0"),
        (
            '[vehicle]\nstations = [{ name = "a", x = "0 m", inertia = "5 kg*m^2" }]\n'
            '[coupling]\nstations = ["a"]\nattachment_radius = "middle"\n',
            "'outer' or 'inner'",
        ),
        (
            '[vehicle]\nstations = [{ name = "a", x = "0 m", inertia = "5 kg*m^2" }]\n'
            '[coupling]\nstations = ["z"]\n',
            "unknown vehicle station 'z'",
        ),
        (
            '[vehicle]\nstations = [{ name = "a", x = "0 m", inertai = "5 kg*m^2" }]\n',
            "did you mean 'inertia'",
        ),
        ("", "no [vehicle] and [coupling]"),
    ],
)
def test_bad_system_case_exits_2(capsys, tmp_path, body, fragment):
    path = tmp_path / "case.toml"
    path.write_text(CASE_HEAD + body)
    code, out, err = run(capsys, "system", str(path), "--assumption", "elastic")
    assert code == 2 and out == "" and fragment in err and "Traceback" not in err


def test_bad_options_exit_2(capsys, tmp_path):
    for argv in (
        ["system", "atlas-fire", "--assumption", "plastic"],
        ["system", "atlas-fire"],
        ["system", "atlas-fire", "--assumption", "elastic", "--method", "guess"],
    ):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2
    code, _, err = run(capsys, "system", "disc-shaft-steel", "--assumption", "viscoelastic")
    assert code == 2 and "viscoelastic needs" in err
    code, _, err = run(
        capsys, "modes", "atlas-fire", "--assumption", "rigid", "-o", str(tmp_path / "no" / "x.png")
    )
    assert code == 2 and "does not exist" in err


def test_system_and_statespace_give_the_same_free_free_frequencies(capsys):
    """One free-free construction: `system --basis free-free` (the coupled eigenproblem) and `statespace
    --basis free-free --undamped` (the state space's poles) list the same frequencies (the 12 `system`
    prints)."""
    import json

    from tests.helpers import run

    code, out, err = run(
        capsys, "system", "atlas-fire", "--assumption", "elastic", "--basis", "free-free", "--json"
    )
    assert code == 0, err
    system = [m["omega_rad_s"] for m in json.loads(out)["modes"][:20]]
    argv = ["statespace", "atlas-fire", "--assumption", "elastic", "--basis", "free-free", "--undamped"]
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    poles = [p["omega_n_rad_s"] for p in json.loads(out)["poles"][: len(system)]]
    np.testing.assert_allclose(poles, system, rtol=1e-9, atol=1e-9)
    assert len(set(np.round(system, 6))) == len(system) == 12  # distinct: a mix-up would show
