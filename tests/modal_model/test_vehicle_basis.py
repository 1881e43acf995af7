"""A vehicle of many stations enters the state space as its lowest modes plus static shapes where forces
enter (modal truncation augmentation): against the same model with every station, over the band."""

from __future__ import annotations

import numpy as np

from modal_model import load_case
from modal_model.coupled.assembly import undamped_modes
from modal_model.statespace.model import MANY_STATIONS, second_order_model
from tests.helpers import direct_response

CASE = "tests/cases/long_shaft.toml"


def test_many_stations_take_modes_and_static_shapes_within_1e_6_of_every_station():
    case = load_case(CASE)
    system, signals = case.system, case.signals
    n = len(system.vehicle.stations)
    assert n > MANY_STATIONS
    auto = second_order_model(system, "elastic", signals, case.damping)
    every = second_order_model(system, "elastic", signals, case.damping, vehicle_modes_count=n)
    assert auto.mass.shape[0] < every.mass.shape[0] / 4
    assert "static shapes at engine, motor" in auto.coupled.settings["vehicle_basis"]
    omega, _ = undamped_modes(every.coupled)
    f = np.concatenate([[0.02 * omega[1]], np.geomspace(0.5 * omega[1], 1.5 * omega[8], 60)]) / (2 * np.pi)
    for output in ("booster_angle", "attach_accel", "twist", "propellant_interface_torque"):
        a = direct_response(auto, 2 * np.pi * f, output)
        b = direct_response(every, 2 * np.pi * f, output)
        assert np.max(np.abs(a - b)) < 1e-6 * np.max(np.abs(b)), output
        assert abs(a[0] - b[0]) < 1e-5 * abs(b[0]), output  # quasi-static: the static shapes hold it


def test_a_small_vehicle_keeps_every_station():
    case = load_case("atlas-fire")
    model = second_order_model(case.system, "elastic", case.signals, case.damping)
    assert "vehicle_basis" not in model.coupled.settings
    assert model.coupled.vehicle.shape[1] >= len(case.vehicle.stations)
