"""The coupling kinds' seam (issue 30, item 2): a coupling kind of a test's own, a torsional oscillator at
each attachment station (the slice's polar inertia on a spring tuned to 30 Hz), registered with
`kinds.register` and no other change, is named by a case, goes through the state space, matches the closed
form of a two-inertia spring per station on the lumped vehicle, builds an FMU that runs, and is gone again
after `kinds.unregister`."""

from __future__ import annotations

import tomllib
from pathlib import Path

import control
import numpy as np
import pytest

from fmu_build.builder import build_fmu
from modal_model import InputError
from modal_model.case import case_from_document
from modal_model.coupled.coupled_model import BondedSlice, CoupledModel
from modal_model.coupled.damping import vehicle_damping_matrix
from modal_model.coupled.kinds import CouplingKind, coupling_kind, register, unregister
from modal_model.models import ModelOptions, torsion_model
from modal_model.statespace.reduction import NONE
from response.run import max_relative_difference, run_fmu, run_statespace
from tests.helpers import CHAIN

TUNED_HZ = 30.0


class Oscillators(CouplingKind):
    """z = [θ (every station); φ_s (an oscillator per attachment)]: J_s φ̈_s = k_s (θ_s − φ_s)."""

    coupling_model = "oscillators"
    basis = "fixed-interface"

    def _build(self, system, law, damping, rigid: bool):
        vehicle = system.vehicle
        index = vehicle.index
        n_v, n_s = len(vehicle.stations), len(system.attachments)
        n = n_v + (0 if rigid else n_s)
        mass, stiffness, c = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        mass[:n_v, :n_v] = vehicle.mass_matrix()
        stiffness[:n_v, :n_v] = vehicle.stiffness_matrix()
        c[:n_v, :n_v] = vehicle_damping_matrix(vehicle, damping)
        rows = np.eye(n)[:n_v]
        bonds = []
        for k, (attachment, piece) in enumerate(zip(system.attachments, system.slices, strict=True)):
            j = index[attachment.station]
            inertia = piece.polar_inertia
            if rigid:
                mass[j, j] += inertia
                momentum, twist = inertia * rows[j], np.zeros(n)
            else:
                o = n_v + k
                spring = inertia * (2 * np.pi * TUNED_HZ) ** 2
                mass[o, o] = inertia
                stiffness[np.ix_([j, o], [j, o])] += spring * np.array([[1.0, -1.0], [-1.0, 1.0]])
                momentum, twist = inertia * np.eye(n)[o], np.eye(n)[o] - rows[j]
            bonds.append(
                BondedSlice(
                    attachment.station, piece, "outer", twist, momentum, lambda r, t=twist: np.outer(r, t)
                )
            )
        return CoupledModel(
            law=law, basis=self.basis, mass=mass, stiffness=stiffness, damping=c,
            constraint=np.zeros((0, n)), vehicle=rows, slices=tuple(bonds),
            settings={"basis": self.basis, "vehicle_modes": n_v, "oscillators": n_s},
        )  # fmt: skip

    def deformable(self, system, law, damping, options):
        return self._build(system, law, damping, rigid=False)

    def rigid(self, system, law, damping, options):
        return self._build(system, law, damping, rigid=True)


@pytest.fixture
def toy():
    register(Oscillators)
    document = tomllib.loads(Path(CHAIN).read_text())
    document["coupling"]["model"] = "oscillators"
    try:
        yield case_from_document("chain-oscillators", CHAIN, document)
    finally:
        unregister(Oscillators)


def _closed_form(case, omega):
    """attach_accel and the bond torques per unit torque at the input: the lumped vehicle's dynamic stiffness
    plus, at each attachment, a two-inertia spring's: Z = −ω² J k / (k − ω² J)."""
    vehicle, system = case.vehicle, case.system
    index = vehicle.index
    k_v, m_v = vehicle.stiffness_matrix(), vehicle.mass_matrix()
    c_v = vehicle_damping_matrix(vehicle, case.damping)
    force = np.zeros(len(index))
    force[index[case.signals.input_station]] = 1.0
    accel, bonds = [], {a.station: [] for a in system.attachments}
    for w in omega:
        dynamic = k_v - w**2 * m_v + 1j * w * c_v
        ratios = {}
        for attachment, piece in zip(system.attachments, system.slices, strict=True):
            inertia = piece.polar_inertia
            spring = inertia * (2 * np.pi * TUNED_HZ) ** 2
            dynamic[index[attachment.station], index[attachment.station]] += (
                -(w**2) * inertia * spring / (spring - w**2 * inertia)
            )
            ratios[attachment.station] = spring / (spring - w**2 * inertia)  # φ / θ
        theta = np.linalg.solve(dynamic, force)
        first = system.attachments[0].station
        accel.append(-(w**2) * theta[index[first]])
        for attachment, piece in zip(system.attachments, system.slices, strict=True):
            s = attachment.station
            bonds[s].append(-(w**2) * piece.polar_inertia * ratios[s] * theta[index[s]])
    return np.array(accel), {s: np.array(v) for s, v in bonds.items()}


def test_a_registered_kind_is_named_by_a_case_and_matches_its_closed_form(toy):
    model = torsion_model(toy, "elastic", ModelOptions(reduction=NONE))
    assert model.settings["coupling_model"] == "oscillators" and model.settings["oscillators"] == 2
    omega = 2 * np.pi * np.array([5.0, 22.0, 29.0, 31.0, 47.0, 120.0])
    h = np.asarray(control.frequency_response(model.ss, omega).complex)[:, 0, :]
    names = list(model.output_units)
    accel, bonds = _closed_form(toy, omega)
    np.testing.assert_allclose(h[names.index("attach_accel")], accel, rtol=1e-8)
    for station, expected in bonds.items():
        np.testing.assert_allclose(
            h[names.index(f"propellant_interface_torque_{station}")], expected, rtol=1e-8
        )
    assert coupling_kind("oscillators", "fixed-interface").__class__ is Oscillators


def test_a_registered_kind_builds_an_fmu_that_runs(toy, tmp_path):
    for law in ("elastic", "rigid"):  # the kind's deformable model and its rigid limit
        model = torsion_model(toy, law)
        path = build_fmu(model, tmp_path / f"{law}.fmu")
        t = np.arange(0.0, 0.3, 1e-3)
        torque = 100.0 * np.sin(2 * np.pi * 25.0 * t)
        history = run_fmu(path, t, torque, next(iter(model.input_units)), list(model.output_units))
        assert max_relative_difference(history, run_statespace(model, t, torque)) < 1e-9


def test_after_unregister_the_kind_is_unknown(toy):
    unregister(Oscillators)
    with pytest.raises(InputError, match="basis"):
        coupling_kind("oscillators", "fixed-interface")
