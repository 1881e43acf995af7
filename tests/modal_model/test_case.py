"""Case files: built-ins, units, and every kind of bad input."""

from __future__ import annotations

import pytest

from modal_model import InputError, builtin_cases, load_case

GOOD = """
title = "test"
[propellant]
outer_radius  = "14.85 in"
inner_radius  = "4.5 in"
length        = "56 in"
density       = "0.0635 lb/in^3"
shear_modulus = "200 psi"
[propellant.viscoelastic]
storage_coefficient = "2.47 psi*s"
storage_exponent    = 1.0
"""


def write(tmp_path, text):
    path = tmp_path / "case.toml"
    path.write_text(text)
    return path


def test_builtins_load_with_si_values():
    assert builtin_cases() == ["atlas-fire", "atlas-fire-star", "disc-shaft-neoprene", "disc-shaft-steel"]
    atlas = load_case("atlas-fire")
    assert atlas.propellant.outer_radius == pytest.approx(14.85 * 0.0254, rel=1e-15)
    assert atlas.propellant.density == pytest.approx(0.0635 * 0.45359237 / 0.0254**3, rel=1e-12)
    assert atlas.propellant.shear_modulus == pytest.approx(200 * 6894.757293168, rel=1e-12)
    assert atlas.materials.viscoelastic.storage_coefficient == pytest.approx(2.47 * 6894.757293168, rel=1e-12)
    assert load_case("disc-shaft-neoprene").materials.viscoelastic is None


def test_path_case_and_propellant_only(tmp_path):
    case = load_case(write(tmp_path, GOOD.split("[propellant.viscoelastic]")[0]))
    assert case.name == "case" and case.materials.viscoelastic is None


def test_metric_units_accepted(tmp_path):
    text = GOOD.replace('"14.85 in"', '"377.19 mm"').replace('"200 psi"', '"1.379 MPa"')
    case = load_case(write(tmp_path, text))
    assert case.propellant.outer_radius == pytest.approx(0.37719)


@pytest.mark.parametrize(
    ("old", "new", "field", "fragment"),
    [
        ('outer_radius  = "14.85 in"\n', "", "propellant.outer_radius", "missing"),
        ("outer_radius", "outer_radus", "propellant.outer_radus", "did you mean 'outer_radius'"),
        ('"14.85 in"', "14.85", "propellant.outer_radius", "string with units"),
        ('"14.85 in"', '"14.85"', "propellant.outer_radius", "dimension"),
        ('"200 psi"', '"200 kg"', "propellant.shear_modulus", "dimension"),
        ('"200 psi"', '"nan psi"', "propellant.shear_modulus", "finite"),
        ('"56 in"', '"-56 in"', "propellant.length", "> 0"),
        ('"56 in"', '"0 in"', "propellant.length", "> 0"),
        ('"4.5 in"', '"15 in"', "propellant.inner_radius", "smaller than outer_radius"),
        ('"200 psi"', '"200 blorps"', "propellant.shear_modulus", "cannot read"),
        ('"2.47 psi*s"', '"2.47 psi"', "propellant.viscoelastic.storage_coefficient", "dimension"),
        (
            "storage_exponent    = 1.0",
            "storage_exponent = -1.0",
            "propellant.viscoelastic.storage_exponent",
            ">= 0",
        ),
        ('title = "test"', 'titel = "test"', "titel", "unknown key"),
    ],
)
def test_bad_case_names_the_field(tmp_path, old, new, field, fragment):
    assert old in GOOD
    with pytest.raises(InputError) as info:
        load_case(write(tmp_path, GOOD.replace(old, new)))
    assert info.value.field == field
    assert fragment in info.value.message


def test_unreadable_and_missing(tmp_path):
    with pytest.raises(InputError, match="not valid TOML"):
        load_case(write(tmp_path, "[propellant\nouter_radius = 1"))
    with pytest.raises(InputError, match="no built-in case or file"):
        load_case(tmp_path / "absent.toml")
    with pytest.raises(InputError, match="missing"):
        load_case(write(tmp_path, 'title = "no propellant"'))
