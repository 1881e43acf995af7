"""Lumped vehicle: closed-form limits, branches, orthogonality, bad input, the Atlas reconstruction."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import InputError, load_case
from modal_model.vehicle import Spring, Station, TorsionVehicle, uniform_shaft, vehicle_modes


def shaft(n_elements: int, length=2.0, d=0.03, rho=8000.0, g=4e10):
    stations, springs = uniform_shaft(length, d, rho, g, length / n_elements, {})
    return TorsionVehicle(tuple(stations), tuple(springs)), np.sqrt(g / rho) / length


def test_uniform_free_free_shaft_tends_to_n_pi_c_over_l():
    """Lumped shaft: ω_n → nπ c/L with O(h²) error (closed-form limit)."""
    errors = []
    for n_el in (100, 200, 400):
        vehicle, c_over_l = shaft(n_el)
        omega = vehicle_modes(vehicle, 6).omega
        exact = np.pi * c_over_l * np.arange(6)
        assert omega[0] == 0.0
        errors.append(np.abs(omega[1:] / exact[1:] - 1).max())
    assert errors[-1] < 2e-4
    np.testing.assert_allclose(np.array(errors[:-1]) / errors[1:], 4.0, rtol=0.02)


def test_two_inertias_on_a_spring():
    v = TorsionVehicle((Station("a", 0.0, 2.0), Station("b", 1.0, 3.0)), (Spring("a", "b", 600.0),))
    m = vehicle_modes(v)
    assert m.omega[1] == pytest.approx(np.sqrt(600.0 * (1 / 2 + 1 / 3)), rel=1e-14)
    np.testing.assert_allclose(m.shapes[0], 1.0)
    assert m.generalized_inertia[0] == pytest.approx(5.0)


def test_branch_with_two_identical_arms_has_a_hub_node_mode():
    """A hub with two identical arms: the antisymmetric mode leaves the hub still, ω² = k/J."""
    st = (Station("hub", 0.0, 5.0), Station("l", -1.0, 1.0), Station("r", 1.0, 1.0), Station("t", 0.0, 2.0))
    sp = (Spring("hub", "l", 100.0), Spring("hub", "r", 100.0), Spring("hub", "t", 50.0))
    m = vehicle_modes(TorsionVehicle(st, sp))
    k = int(np.argmin(np.abs(m.omega - 10.0)))
    assert m.omega[k] == pytest.approx(10.0, rel=1e-12)
    assert abs(m.at("hub")[k]) < 1e-12 and abs(m.at("t")[k]) < 1e-12


def test_atlas_vehicle_is_a_tree_and_modes_are_orthogonal():
    vehicle = load_case("atlas-fire").vehicle
    assert len(vehicle.stations) == 40 and len(vehicle.springs) == 39
    m = vehicle_modes(vehicle)
    gram = m.shapes @ np.diag(vehicle.inertias) @ m.shapes.T
    off = gram / np.sqrt(np.outer(np.diag(gram), np.diag(gram))) - np.eye(m.n_modes)
    assert np.abs(off).max() < 1e-10
    assert m.generalized_inertia[0] == pytest.approx(vehicle.total_inertia, rel=1e-14)
    assert m.rigid.sum() == 1


def test_propellant_inertia_in_the_table_matches_table_iv():
    """With − without column (stations 29, 36, 37, 38) against the Table IV cylinder: 3.8 % apart."""
    case = load_case("atlas-fire")
    index = case.vehicle.index
    extra = sum(
        v - case.vehicle.inertias[index[k]] for k, v in dict(case.sections["vehicle"].with_propellant).items()
    )
    assert set(dict(case.sections["vehicle"].with_propellant)) == {"29", "36", "37", "38"}
    assert extra / case.propellant.polar_inertia == pytest.approx(0.962, abs=0.002)


@pytest.mark.parametrize(
    ("stations", "springs", "fragment"),
    [
        ((("a", 1.0), ("b", 1.0)), (("a", "c", 1.0),), "unknown station 'c'"),
        ((("a", 1.0), ("b", 1.0), ("c", 1.0)), (("a", "b", 1.0),), "disconnected"),
        ((("a", -1.0), ("b", 1.0)), (("a", "b", 1.0),), "inertia: must be > 0"),
        ((("a", 1.0), ("a", 1.0)), (("a", "b", 1.0),), "duplicate"),
        ((("a", 1.0), ("b", 1.0)), (("a", "b", 0.0),), "stiffness: must be > 0"),
        ((("a", 1.0), ("b", 1.0)), (("a", "a", 1.0),), "two different stations"),
    ],
)
def test_bad_vehicle_is_rejected(stations, springs, fragment):
    with pytest.raises(InputError, match=fragment):
        TorsionVehicle(
            tuple(Station(n, 0.0, i) for n, i in stations), tuple(Spring(a, b, k) for a, b, k in springs)
        )


def test_bad_mode_count():
    vehicle, _ = shaft(10)
    with pytest.raises(InputError, match="vehicle-modes"):
        vehicle_modes(vehicle, 50)
