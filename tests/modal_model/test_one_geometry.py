"""One geometry for a grain with a bore (issue 30, item 6): where [coupling] gives the bore, the propellant's
inner radius may be left out (the bore's smallest then), is refused where it contradicts the bore, and
`case` gives the mass and polar inertia of the grain as modelled, here against the closed form of a cone
frustum's bore: ∫ Ri² dx = l (a² + a b + b²) / 3 for Ri linear from a to b."""

from __future__ import annotations

import copy
import math

import pytest

from modal_model import InputError, load_case
from modal_model.case import case_from_document
from response.report.case_report import case_summary

INCH = 0.0254
WIDENING = [{"x": "0 in", "radius": "4.5 in"}, {"x": "56 in", "radius": "7.5 in"}]


def _document(inner: str | None) -> dict:
    document = copy.deepcopy(load_case("atlas-fire").to_document())
    document["coupling"] |= {"model": "continuum", "bore": WIDENING}
    if inner is None:
        document["propellant"].pop("inner_radius")
    else:
        document["propellant"]["inner_radius"] = inner
    return document


def test_the_bore_is_the_geometry_when_the_inner_radius_is_left_out():
    case = case_from_document("widening", "test", _document(None))
    assert case.propellant.inner_radius == pytest.approx(4.5 * INCH, rel=1e-12)
    a, b, c = 4.5 * INCH, 7.5 * INCH, case.propellant
    length = c.length
    mass = c.density * math.pi * (c.outer_radius**2 * length - length * (a * a + a * b + b * b) / 3)
    fourth = (b**5 - a**5) / (5 * (b - a)) * length  # ∫ Ri⁴ dx
    polar = c.density * math.pi / 2 * (c.outer_radius**4 * length - fourth)
    summary = case_summary(case)["propellant"]
    assert summary["mass_kg"] == pytest.approx(mass, rel=1e-12)
    assert summary["polar_inertia_kg_m2"] == pytest.approx(polar, rel=1e-12)
    assert summary["mass_kg"] < 0.95 * c.mass  # not the 4.5 in cylinder's: the bore widens
    again = case_from_document("widening", "test", case.to_document())  # the file leaves it out again
    assert "inner_radius" not in case.to_document()["propellant"]
    assert again.propellant == case.propellant


def test_an_inner_radius_within_the_bore_gives_the_same_model():
    left_out, given = (case_from_document("w", "test", _document(i)) for i in (None, "6 in"))
    assert left_out.system.grain().polar_inertia() == given.system.grain().polar_inertia()


@pytest.mark.parametrize("inner", ["1 in", "8 in"])
def test_an_inner_radius_that_contradicts_the_bore_is_refused(inner):
    with pytest.raises(InputError) as caught:
        case_from_document("w", "test", _document(inner))
    assert caught.value.field == "propellant.inner_radius" and "contradicts the bore" in caught.value.message


def test_without_a_bore_the_inner_radius_is_required():
    document = copy.deepcopy(load_case("atlas-fire").to_document())
    document["propellant"].pop("inner_radius")
    with pytest.raises(InputError) as caught:
        case_from_document("w", "test", document)
    assert caught.value.field == "propellant.inner_radius" and "missing" in caught.value.message


def test_a_solid_star_gives_its_own_span():
    case = load_case("atlas-fire-star")
    low, high = case.sections["coupling"].bore_span(case.propellant.length)
    assert low == pytest.approx(0.08, rel=1e-3) and high == pytest.approx(0.1564, rel=1e-3)
    assert low <= case.propellant.inner_radius <= high  # its file's 4.5 in lies within the star
