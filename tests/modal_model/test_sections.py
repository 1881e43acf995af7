"""Section torques (:mod:`modal_model.statespace.sections`), checked by what they must obey, not by the rows
they are made of: Holzer's hand method on a chain (torque passed from the free end, station by station), each
station's equilibrium with its inertial torque from an acceleration port, the propellant's bond torque and the
applied torque (on a tree and on a graph with a loop, with modal and discrete damping), and the inertia-relief
limit at low frequency."""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest

from modal_model import load_case
from modal_model.coupled.damping import Damping, ModalRatio
from modal_model.statespace.sections import vehicle_sections
from modal_model.vehicle import Spring
from tests.helpers import CHAIN, full_model


def _response(model, omega):
    h = np.asarray(control.frequency_response(model.ss, omega).complex)[:, 0, :]
    return dict(zip(model.output_units, h, strict=True))


def _holzer_chain(inertias, springs, dampers, omega):
    """Section torques per unit input torque at the first station of a chain, by Holzer's method: θ = 1 at
    the free end, each section passing on the inertial torque of everything beyond it."""
    n = len(inertias)
    theta = np.ones(omega.size, dtype=complex)
    carried = np.zeros(omega.size, dtype=complex)  # torque the section before station k applies to it
    torques = []
    for k in range(n - 1, 0, -1):
        carried = carried - omega**2 * inertias[k] * theta
        torques.append(carried.copy())
        theta = theta + carried / (springs[k - 1] + 1j * omega * dampers[k - 1])
    applied = carried - omega**2 * inertias[0] * theta
    return [t / applied for t in reversed(torques)]


def test_chain_against_holzer():
    """The chain case (springs a-b, b-c, a damper on a-b; no modal damping) with the rigid propellant: each
    station carries its slice's polar inertia (the cylinder's, shared by the inertia columns)."""
    case = load_case(CHAIN)
    model = full_model(case, "rigid", section_torques=True)
    omega = 2 * np.pi * np.array([2.0, 7.0, 13.0, 19.0])
    h = _response(model, omega)
    system = case.system
    propellant = {a.station: s.polar_inertia for a, s in zip(system.attachments, system.slices, strict=True)}
    inertias = [s.inertia + propellant.get(s.name, 0.0) for s in case.vehicle.stations]
    expected = _holzer_chain(inertias, [2e5, 1.5e5], [20.0, 0.0], omega)
    for name, hand in zip(("section_torque_a_b", "section_torque_b_c"), expected, strict=True):
        np.testing.assert_allclose(h[name], hand, rtol=1e-9)
    assert np.abs(h["section_torque_a_b"] / h["section_torque_b_c"]).min() > 1.05  # a mix-up would fail


def _equilibrium_gap(case, assumption):
    """Largest |J θ̈ − f − Σ_in T + Σ_out T + bond| over stations and frequencies, relative to the largest
    section torque, from the full model's frequency response (accelerations from ports)."""
    stations = case.vehicle.names
    case = case.with_ports(outputs=[f"acc_{n}=accel:{n}" for n in stations])
    model = full_model(case, assumption, section_torques=True)
    omega = 2 * np.pi * np.geomspace(5.0, 200.0, 9)
    h = _response(model, omega)
    sections = vehicle_sections(case.vehicle, case.damping)
    largest = max(np.abs(h[s.name]).max() for s in sections)
    gap = 0.0
    for station in case.vehicle.stations:
        n = station.name
        balance = station.inertia * h[f"acc_{n}"] - (1.0 if n == case.signals.input_station else 0.0)
        balance = balance + h.get(f"propellant_interface_torque_{n}", 0.0)
        for s in sections:
            balance = balance + (h[s.name] if s.a == n else 0.0) - (h[s.name] if s.b == n else 0.0)
        gap = max(gap, float(np.abs(balance).max()) / largest)
    return gap, sections


@pytest.mark.parametrize("assumption", ["elastic", "prony", "rigid"])
def test_every_station_of_atlas_is_in_equilibrium(assumption):
    """A tree, 2 % modal vehicle damping: the modal damping's forces routed through the springs."""
    gap, sections = _equilibrium_gap(load_case("atlas-fire"), assumption)
    assert len(sections) == 39
    assert gap < 1e-9, gap


def test_a_graph_with_a_loop_is_in_equilibrium_too():
    """The chain closed by a spring a-c, with modal damping: the flow is shared in proportion to stiffness
    and still balances every station."""
    case = load_case(CHAIN)
    section = case.sections["vehicle"]
    looped = dataclasses.replace(section, springs=(*section.springs, Spring("a", "c", 5e4)))
    case = case.with_section("vehicle", looped).with_section(
        "damping", Damping(vehicle_ratio=0.03, propellant=ModalRatio(0.05))
    )
    gap, sections = _equilibrium_gap(case, "elastic")
    assert [s.label for s in sections] == ["a-b", "b-c", "a-c"]
    assert gap < 1e-9, gap


def test_inertia_relief_at_low_frequency():
    """Far below the first mode the vehicle moves rigidly: a section passes the input's share of the inertia
    beyond it, T (J beyond) / J total."""
    case = load_case("atlas-fire")
    model = full_model(case, "rigid", section_torques=True)
    h = _response(model, np.array([2 * np.pi * 0.01]))
    inertias = {s.name: s.inertia for s in case.vehicle.stations}
    for attachment, piece in zip(case.system.attachments, case.system.slices, strict=True):
        inertias[attachment.station] += piece.polar_inertia
    total = sum(inertias.values())
    # station 24 (the input) is the end of the booster branch 20-24: section 23-24 carries everything else
    beyond_24 = total - inertias["24"]
    np.testing.assert_allclose(h["section_torque_23_24"].real, -beyond_24 / total, rtol=1e-6, atol=1e-8)
    # section 33-34: station 34 alone is beyond it, away from the input (to 1e-8 of the input: the
    # dense solve at 0.01 Hz, under the rigid roll's 1/s², leaves round-off of that order)
    np.testing.assert_allclose(h["section_torque_33_34"].real, inertias["34"] / total, rtol=1e-6, atol=1e-8)
