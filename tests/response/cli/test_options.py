"""One vocabulary, and every option acts or is refused: the cases a new user met (issue 20, items 5-7),
each refused in one line with exit 2 before any work, and the spellings every command accepts."""

from __future__ import annotations

import json

import pytest

from tests.helpers import run


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["system", "atlas-fire", "--assumption", "prony", "--method", "fe"], "--method: prony damps itself"),
        (["system", "atlas-fire", "--assumption", "prony", "--method", "lagrange"], "--method: prony damps"),
        (["propellant", "atlas-fire", "-o", "{tmp}/el.png"], "-o: a figure is drawn for --assumption prony"),
        (["propellant", "atlas-fire", "--temperature", "-20 degC"], "--temperature: acts on a temperature"),
        (["statespace", "atlas-fire", "--assumption", "elastic", "--temperature=-20degC"], "--temperature"),
        (["propellant", "atlas-fire", "--assumption", "prony", "-o", "{tmp}/x.txt"], "must end in .png"),
        (["modes", "atlas-fire", "--assumption", "elastic", "-o", "{tmp}/m.txt"], "must end in .png"),
        (["bode", "atlas-fire", "-o", "{tmp}/b.txt"], "-o: a figure must end in .png, .pdf, .svg"),
        (["bode", "atlas-fire", "--frequency-range", "100 Hz", "10 Hz", "-o", "{tmp}/b.png"], "LOW < HIGH"),
        (["bode", "atlas-fire", "--frequency-range", "1 m", "10 Hz", "-o", "{tmp}/b.png"], "frequency"),
        (["statespace", "atlas-fire", "--assumption", "elastic", "--reduce", "0"], "--reduce"),
        (
            ["statespace", "atlas-fire", "--assumption", "elastic", "--reduce", "1e-6", "--states", "9"],
            "not both",
        ),
        (["statespace", "atlas-fire", "--assumption", "elastic", "--states", "100000"], "--states"),
        (
            [
                "system",
                "atlas-fire",
                "--coupling-model",
                "continuum",
                "--assumption",
                "elastic",
                "--basis",
                "free-free",
            ],
            "--basis: the continuum grain is reduced in its fixed-interface basis only",
        ),
        (["system", "atlas-fire-star", "--assumption", "elastic", "--basis", "free-free"], "solid grain"),
    ],
)
def test_an_option_that_would_not_act_is_refused_in_one_line(capsys, tmp_path, argv, fragment):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    code, _out, err = run(capsys, *argv)
    assert code == 2 and fragment in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # checked before any work: nothing written


@pytest.mark.parametrize("spelling", [["--temperature=-20degC"], ["--temperature", "-20 degC"],
                                      ["--temperature", "253.15 K"], ["--temperature=-4degF"]])  # fmt: skip
def test_a_temperature_in_any_spelling(capsys, spelling):
    code, out, err = run(capsys, "system", "atlas-fire", "--assumption", "prony", *spelling, "--json")
    assert code == 0, err
    kelvin = json.loads(out)["settings"]["law"]["temperature_k"]
    assert kelvin == pytest.approx(253.15, abs=1e-9)


def test_version(capsys):
    from response.cli import main

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.startswith("lvtorsion ")


def test_every_fixed_list_is_a_choice(capsys):
    """--assumption offers the list on every command that takes one (fmu took free text; compare runs every
    law); the propellant's own command the deformable laws only."""
    from response.cli import main

    for command in ("propellant", "system", "modes", "statespace", "bode", "fmu", "dispersion"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        laws = "elastic,viscoelastic,prony" + ("" if command == "propellant" else ",rigid")
        assert f"--assumption {{{laws}}}" in text, command
