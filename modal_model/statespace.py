"""State-space torsion model of the coupled system (primal form), with optional damping.

Construction:

1. Component coordinates z = [q of every slice, c of the vehicle] with diagonal inertia and stiffness
   (eqs 3-40, 3-41), the damping matrix of :mod:`modal_model.damping`, and the bond G z = 0 (eq 3-46);
   the rigid assumption has only vehicle coordinates (propellant inertia lumped) and no constraint.
2. z = Z y with Z an orthonormal null-space basis of G (the primal form of :func:`couple`).
3. The undamped modes of (Zᵀ K Z, Zᵀ M Z), mass-normalized: y = Φ u, so that M̃ = I, K̃ = diag(ω²) and
   C̃ = Φᵀ Zᵀ C Z Φ, a full matrix: non-proportional damping is kept exactly.
4. Balanced modal states x = [ω u; u̇] (u itself for the rigid roll, ω = 0): ẋ = A x + B T with
   A = [[0, Ω'], [−Ω, −C̃]] (Ω' = Ω with 1 for the rigid roll), B = [0; Φᵀ Zᵀ f].

The free-free rigid roll stays in the model as a double integrator (ω = 0, undamped): angle outputs are
absolute (inertial) rotations and grow under a net torque; ``twist`` and ``propellant_twist`` are
relative and stay bounded. Truncation keeps the lowest system modes; it drops the quasi-static (residual)
flexibility of the discarded modes, so the static twist per torque is slightly low (measured in
docs/VALIDATION.md).

Signals (names are a contract shared with the FMU):

* input ``<name>_torque`` [N·m]: roll torque at the input station (``booster_torque`` at the aft end of the
  booster branch for atlas-fire, ``shaker_torque`` for the disc-shaft rig);
* outputs ``attach_angle`` [rad], ``attach_rate`` [rad/s], ``attach_accel`` [rad/s²] at the first
  attachment station; ``<name>_angle`` [rad] at the input station; ``twist`` = attach_angle − <name>_angle;
  ``propellant_interface_torque`` [N·m], the torque through the propellant–case bond summed over slices;
  ``propellant_interface_shear_stress`` [Pa] = that torque / (2π R0² l); ``propellant_twist`` [rad], the
  bore's rotation relative to the outer radius, φ(Ri) − φ(R0), of the first slice (0 when rigid).

The interface torque is the rate of change of the propellant's angular momentum H = 2π l δ ∫ r² ρ̇ dr. By
orthogonality (eq B-8) with the rigid rotation p_0 = r/R0, only q_0 contributes: H = J_p q̇_0, so the torque
is J_p q̈_0 per slice (the bond stress cannot be had from p_n' − p_n/R0, which is zero at R0 for every
free-free mode).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np
from scipy import linalg

from .coupling import (
    DEFAULT_PROPELLANT_MODES,
    Assumption,
    PropellantVehicle,
    component_modes,
    synthesis_matrices,
)
from .damping import Damping, propellant_modal_damping
from .errors import InputError
from .vehicle import VehicleModes, vehicle_modes


@dataclass(frozen=True)
class Signals:
    """Where the input acts and what it is called: ``<name>_torque`` in, ``<name>_angle`` out."""

    input_station: str
    name: str = "booster"

    @property
    def input(self) -> str:
        return f"{self.name}_torque"

    @property
    def input_angle(self) -> str:
        return f"{self.name}_angle"

    def output_units(self) -> dict[str, str]:
        """Output names in contract order with their units."""
        return {
            "attach_angle": "rad",
            "attach_rate": "rad/s",
            "attach_accel": "rad/s^2",
            self.input_angle: "rad",
            "twist": "rad",
            "propellant_interface_torque": "N*m",
            "propellant_interface_shear_stress": "Pa",
            "propellant_twist": "rad",
        }


@dataclass(frozen=True, eq=False)
class SecondOrderModel:
    """M z̈ + C ż + K z = f T subject to G z = 0, with output rows (result object, component coordinates).

    ``displacement_rows[name] · z`` gives an angle-type output, ``acceleration_rows[name] · z̈`` an
    acceleration-type one; rates are displacement rows applied to ż.
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    constraint: np.ndarray
    force: np.ndarray
    displacement_rows: dict[str, np.ndarray]
    acceleration_rows: dict[str, np.ndarray]


def _vehicle_damping(vm: VehicleModes, damping: Damping) -> np.ndarray:
    c = np.diag(2.0 * damping.vehicle_ratio * vm.omega * vm.generalized_inertia)
    if damping.discrete_dampers and vm.vehicle.dampers:
        c += vm.shapes @ vm.vehicle.damping_matrix() @ vm.shapes.T
    return c


def second_order_model(
    system: PropellantVehicle,
    assumption: Assumption,
    signals: Signals,
    damping: Damping,
    *,
    propellant_modes: int = DEFAULT_PROPELLANT_MODES,
    vehicle_modes_count: int | None = None,
) -> SecondOrderModel:
    """The damped second-order model in component coordinates, before the constraint is eliminated."""
    assumption = system.check_assumption(assumption)
    index = system.vehicle.index
    if signals.input_station not in index:
        raise InputError("vehicle.input_station", f"unknown station {signals.input_station!r}")
    slices = system.slices
    stress_area = 2.0 * np.pi * system.propellant.outer_radius**2 * system.propellant.length
    first = system.attachments[0].station
    if assumption == "rigid":
        vm = vehicle_modes(system.rigid_vehicle(), vehicle_modes_count)
        n = vm.n_modes
        torque = sum(
            s.polar_inertia * vm.at(a.station) for a, s in zip(system.attachments, slices, strict=True)
        )
        disp = {
            "attach": vm.at(first),
            "input": vm.at(signals.input_station),
            "propellant_twist": np.zeros(n),
        }
        return SecondOrderModel(
            np.diag(vm.generalized_inertia),
            np.diag(vm.generalized_inertia * vm.omega**2),
            _vehicle_damping(vm, damping),
            np.zeros((0, n)),
            vm.at(signals.input_station).copy(),
            disp,
            {"torque": torque, "stress": torque / stress_area},
        )
    comps = component_modes(system, assumption, propellant_modes, vehicle_modes_count)
    m, k, g, blocks = synthesis_matrices(system, comps)
    n = m.size
    n_v = comps.vehicle.n_modes
    c = np.zeros((n, n))
    storage = assumption == "viscoelastic"
    for a, block, modes, omega in zip(
        system.attachments, blocks, comps.propellant, comps.propellant_omega, strict=True
    ):
        c[block, block] = np.diag(
            propellant_modal_damping(
                damping, modes, omega, system.propellant.shear_modulus, system.viscoelastic, storage, a.share
            )
        )
    c[-n_v:, -n_v:] = _vehicle_damping(comps.vehicle, damping)

    def vehicle_row(station: str) -> np.ndarray:
        row = np.zeros(n)
        row[-n_v:] = comps.vehicle.at(station)
        return row

    torque = np.zeros(n)
    for block, s in zip(blocks, slices, strict=True):
        torque[block.start] = s.polar_inertia  # H = J_p q̇_0 (orthogonality with p_0)
    twist = np.zeros(n)
    cyl = system.propellant
    faces = comps.propellant[0].shape(np.array([cyl.inner_radius, cyl.outer_radius]))
    twist[blocks[0]] = cyl.outer_radius * (faces[:, 0] / cyl.inner_radius - faces[:, 1] / cyl.outer_radius)
    force = vehicle_row(signals.input_station)
    disp = {"attach": vehicle_row(first), "input": force.copy(), "propellant_twist": twist}
    return SecondOrderModel(
        np.diag(m), np.diag(k), c, g, force, disp, {"torque": torque, "stress": torque / stress_area}
    )


@dataclass(frozen=True, eq=False)
class TorsionStateSpace:
    """A state-space torsion model for one propellant assumption (result object).

    Attributes
    ----------
    ss : control.StateSpace
        Continuous time, SI, with named input, outputs and states.
    input_units, output_units, state_units : dict
        Signal name -> unit string.
    omega : numpy.ndarray
        Undamped system frequencies of the modes kept [rad/s] (rigid roll first).
    assumption : str
    damping : Damping
    settings : dict
        Component modes, truncation: what produced the model.
    second_order : SecondOrderModel
        The component-coordinate model it was reduced from (for verification).
    """

    ss: control.StateSpace
    input_units: dict[str, str]
    output_units: dict[str, str]
    state_units: dict[str, str]
    omega: np.ndarray
    assumption: str
    damping: Damping
    settings: dict = field(default_factory=dict)
    second_order: SecondOrderModel | None = field(default=None, repr=False)

    def arrays(self) -> dict[str, np.ndarray]:
        """A, B, C, D and the name/unit string arrays (what the .npz export and the FMU carry)."""
        return {
            "A": np.asarray(self.ss.A, dtype=float),
            "B": np.asarray(self.ss.B, dtype=float),
            "C": np.asarray(self.ss.C, dtype=float),
            "D": np.asarray(self.ss.D, dtype=float),
            "input_names": np.array(list(self.input_units), dtype=str),
            "output_names": np.array(list(self.output_units), dtype=str),
            "state_names": np.array(list(self.state_units), dtype=str),
            "input_units": np.array(list(self.input_units.values()), dtype=str),
            "output_units": np.array(list(self.output_units.values()), dtype=str),
        }


def to_statespace(
    system: PropellantVehicle,
    assumption: Assumption,
    signals: Signals,
    damping: Damping,
    *,
    propellant_modes: int = DEFAULT_PROPELLANT_MODES,
    vehicle_modes_count: int | None = None,
    max_modes: int | None = None,
    cutoff_hz: float | None = None,
) -> TorsionStateSpace:
    """Reduce the coupled system to a continuous-time state-space model.

    Parameters
    ----------
    system : PropellantVehicle
    assumption : {"elastic", "viscoelastic", "rigid"}
    signals : Signals
        Input station and signal names.
    damping : Damping
        All-zero (:data:`modal_model.damping.UNDAMPED`) gives the report's undamped system.
    propellant_modes, vehicle_modes_count : int
        Component modes (defaults as in :func:`modal_model.coupling.couple`).
    max_modes : int, optional
        Keep only the lowest `max_modes` system modes (rigid roll included; >= 1).
    cutoff_hz : float, optional
        Keep only system modes with f <= cutoff_hz (the rigid roll is always kept).

    Returns
    -------
    TorsionStateSpace
        2 states per kept mode: ``mode<k>_x`` = ω_k u_k (u_0 for the rigid roll) and ``mode<k>_v`` = u̇_k.
    """
    model = second_order_model(
        system,
        assumption,
        signals,
        damping,
        propellant_modes=propellant_modes,
        vehicle_modes_count=vehicle_modes_count,
    )
    settings = {
        "propellant_modes": propellant_modes if assumption != "rigid" else 0,
        "vehicle_modes": vehicle_modes_count or len(system.vehicle.stations),
        "input_station": signals.input_station,
    }
    return reduce(model, signals, assumption, damping, settings, max_modes=max_modes, cutoff_hz=cutoff_hz)


def reduce(
    model: SecondOrderModel,
    signals: Signals,
    assumption: str,
    damping: Damping,
    settings: dict,
    *,
    max_modes: int | None = None,
    cutoff_hz: float | None = None,
) -> TorsionStateSpace:
    """Steps 2-4 of the module docstring: eliminate the bond, undamped system modes, A, B, C, D."""
    basis = linalg.null_space(model.constraint) if model.constraint.shape[0] else np.eye(model.mass.shape[0])
    mr = basis.T @ model.mass @ basis
    kr = basis.T @ model.stiffness @ basis
    omega2, phi = linalg.eigh(0.5 * (kr + kr.T), 0.5 * (mr + mr.T))
    omega2[0] = 0.0  # the one rigid roll of a connected free-free system (round-off otherwise)
    omega = np.sqrt(np.clip(omega2, 0.0, None))
    keep = np.ones(omega.size, dtype=bool)
    if max_modes is not None:
        if isinstance(max_modes, bool) or not isinstance(max_modes, int | np.integer) or max_modes < 1:
            raise InputError("modes", f"truncation must keep at least 1 mode; got {max_modes!r}")
        keep[int(max_modes) :] = False
    if cutoff_hz is not None:
        if not np.isfinite(cutoff_hz) or cutoff_hz <= 0.0:
            raise InputError("cutoff", f"must be a frequency > 0 Hz; got {cutoff_hz!r}")
        keep &= (omega / (2 * np.pi) <= cutoff_hz) | (np.arange(omega.size) == 0)
    t = basis @ phi[:, keep]  # component coordinates per modal coordinate
    omega = omega[keep]
    n = omega.size
    c_modal = t.T @ model.damping @ t
    # The rigid roll carries no damping (no strain rate, no relative rotation); only round-off in its
    # eigenvector (up to 1e-9) leaves entries here. Zeroing them keeps the double integrator exactly
    # decoupled, which the FMU's modal stepping relies on.
    c_modal[0, :] = 0.0
    c_modal[:, 0] = 0.0
    f_modal = t.T @ model.force
    # Balanced modal states x = [ω u (u for the rigid roll); u̇]: A = [[0, Ω'], [−Ω, −C̃]] with Ω' = Ω except
    # 1 for the rigid roll. Entries stay of order ω instead of ω², which keeps the matrix exponential of the
    # FMU and any importer's integrator well conditioned.
    scale = np.where(omega > 0.0, omega, 1.0)
    a = np.block([[np.zeros((n, n)), np.diag(scale)], [-np.diag(omega), -c_modal]])
    b = np.concatenate([np.zeros(n), f_modal])[:, None]

    def disp(row: np.ndarray) -> np.ndarray:
        return np.concatenate([(row @ t) / scale, np.zeros(n)])

    def rate(row: np.ndarray) -> np.ndarray:
        return np.concatenate([np.zeros(n), row @ t])

    def accel(row: np.ndarray) -> tuple[np.ndarray, float]:
        r = row @ t  # ü = −Ω (ω u) − C̃ u̇ + f̃ T
        return np.concatenate([-r * omega, -r @ c_modal]), float(r @ f_modal)

    rows = model.displacement_rows
    acc_attach, d_attach = accel(rows["attach"])
    acc_torque, d_torque = accel(model.acceleration_rows["torque"])
    acc_stress, d_stress = accel(model.acceleration_rows["stress"])
    c_rows = [
        disp(rows["attach"]),
        rate(rows["attach"]),
        acc_attach,
        disp(rows["input"]),
        disp(rows["attach"] - rows["input"]),
        acc_torque,
        acc_stress,
        disp(rows["propellant_twist"]),
    ]
    d_rows = [0.0, 0.0, d_attach, 0.0, 0.0, d_torque, d_stress, 0.0]
    output_units = signals.output_units()
    state_units = {f"mode{k}_x": "kg^0.5*m*rad/s" if omega[k] > 0 else "kg^0.5*m*rad" for k in range(n)} | {
        f"mode{k}_v": "kg^0.5*m*rad/s" for k in range(n)
    }
    ss = control.ss(
        a,
        b,
        np.array(c_rows),
        np.array(d_rows)[:, None],
        inputs=[signals.input],
        outputs=list(output_units),
        states=list(state_units),
        name=f"lvtorsion_{assumption}",
    )
    settings = settings | {"system_modes_kept": n, "max_modes": max_modes, "cutoff_hz": cutoff_hz}
    return TorsionStateSpace(
        ss, {signals.input: "N*m"}, output_units, state_units, omega, assumption, damping, settings, model
    )
