"""State-space torsion model of the coupled system, with optional damping.

Construction:

1. The coupled model in component coordinates z (:mod:`modal_model.assembly`): mass, stiffness and
   damping matrices, the free-free bond G z = 0 where that basis is used, output rows.
2. z = Z y with Z an orthonormal null-space basis of G (the identity without a constraint).
3. The undamped modes of (Zᵀ K Z, Zᵀ M Z), mass-normalized: y = Φ u, so that M̃ = I, K̃ = diag(ω²) and
   C̃ = Φᵀ Zᵀ C Z Φ, a full matrix: non-proportional damping is kept exactly.
4. Balanced modal states x = [ω u (u for the rigid roll); u̇]: ẋ = A x + B T with
   A = [[0, Ω'], [−Ω, −C̃]] (Ω' = Ω with 1 for the rigid roll), B = [0; Φᵀ Zᵀ f].

The free-free rigid roll stays in the model as a double integrator (ω = 0, undamped): angle outputs are
absolute (inertial) rotations and grow under a net torque; twists are relative and stay bounded.
Truncation keeps the lowest system modes; it drops the quasi-static (residual) flexibility of the
discarded modes, so the static twist per torque is slightly low (measured in docs/VALIDATION.md).

Signals (names are a contract shared with the FMU), :func:`output_units`:

* input ``<name>_torque`` [N·m]: roll torque at the input station (``booster_torque`` at the aft end of the
  booster branch for atlas-fire, ``shaker_torque`` for the disc-shaft rig);
* ``attach_angle`` [rad], ``attach_rate`` [rad/s], ``attach_accel`` [rad/s²] at the first attachment
  station; ``<name>_angle`` [rad] at the input station; ``twist`` = attach_angle − <name>_angle;
  ``propellant_interface_torque`` [N·m], the torque through all the bonds;
* per slice, named by its station s: ``propellant_twist_<s>`` [rad], the free face's rotation relative to
  the bonded face (the bore against the case for a case bond); ``propellant_interface_torque_<s>`` [N·m];
  ``propellant_interface_shear_stress_<s>`` [Pa] = that torque / (2π a² l_s), a the bond radius;
* then the ports (:mod:`modal_model.ports`): inputs [N·m] after the default one, outputs (angle, rate,
  accel at a station; twist between two) after the default ones. B and D have one column per input.

The bond torque of a slice is the rate of change of its angular momentum H = 2π l δ ∫ r² ρ̇ dr, an
acceleration-type output. Accelerations feed through: D = r · z̈ for a unit torque with the states at rest,
solved from the mass matrix itself (and the bond) on the part of the structure the input reaches, so D is
exactly zero where no input acts at the output's station; a truncated model uses the kept modes' sum.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from typing import Literal

import control
import numpy as np
from scipy import linalg
from scipy.sparse import csgraph

from .assembly import CoupledModel, assemble, undamped_modes
from .damping import Damping
from .errors import InputError
from .ports import InputPort, OutputPort, check_unique
from .system import DEFAULT_BASIS, Assumption, Basis, PropellantVehicle

OutputKind = Literal["angle", "rate", "accel"]


@dataclass(frozen=True)
class Signals:
    """The model's signals: ``<name>_torque`` in at `input_station`, ``<name>_angle`` out there, and the
    ports (:mod:`modal_model.ports`): more torque inputs and more outputs, after the default ones."""

    input_station: str
    name: str = "booster"
    input_ports: tuple[InputPort, ...] = ()
    output_ports: tuple[OutputPort, ...] = ()

    @property
    def input(self) -> str:
        return f"{self.name}_torque"

    @property
    def input_angle(self) -> str:
        return f"{self.name}_angle"

    @property
    def inputs(self) -> dict[str, str]:
        """Input name -> station, the default input first."""
        return {self.input: self.input_station} | {p.name: p.station for p in self.input_ports}

    def with_ports(self, inputs: tuple[InputPort, ...] = (), outputs: tuple[OutputPort, ...] = ()) -> Signals:
        """These signals with more ports (after the ones they have)."""
        return dataclasses.replace(
            self,
            input_ports=self.input_ports + tuple(inputs),
            output_ports=self.output_ports + tuple(outputs),
        )

    @staticmethod
    def slice_label(station: str) -> str:
        """The suffix of a slice's outputs: its station name with non-identifier characters as ``_``."""
        return re.sub(r"\W", "_", station)


#: ``keep``: the rigid roll in the model (default); ``exclude``: the elastic part only (to_statespace).
RIGID_ROLL = ("keep", "exclude")

#: Per-slice output kinds: prefix -> unit.
SLICE_OUTPUTS = {
    "propellant_twist": "rad",
    "propellant_interface_torque": "N*m",
    "propellant_interface_shear_stress": "Pa",
}


def slice_output(prefix: str, station: str) -> str:
    """The name of one slice's output, e.g. ``propellant_twist_36``."""
    return f"{prefix}_{Signals.slice_label(station)}"


def output_units(signals: Signals, system: PropellantVehicle) -> dict[str, str]:
    """Output names in contract order with their units (see the module docstring)."""
    stations = [a.station for a in system.attachments]
    labels = [Signals.slice_label(s) for s in stations]
    if len(set(labels)) != len(labels):
        raise InputError("coupling.stations", f"slice output names collide: {', '.join(stations)}")
    units = {
        "attach_angle": "rad",
        "attach_rate": "rad/s",
        "attach_accel": "rad/s^2",
        signals.input_angle: "rad",
        "twist": "rad",
        "propellant_interface_torque": "N*m",
    }
    for prefix, unit in SLICE_OUTPUTS.items():
        units |= {slice_output(prefix, s): unit for s in stations}
    inputs = [signals.input, *(p.name for p in signals.input_ports)]
    check_unique([*inputs, *units, *(p.name for p in signals.output_ports)], "ports")
    return units | {p.name: p.unit for p in signals.output_ports}


@dataclass(frozen=True, eq=False)
class SecondOrderModel:
    """M z̈ + C ż + K z = F T subject to G z = 0, with output rows (result object, component coordinates).

    ``force`` F has one column per input torque T (:attr:`Signals.inputs` order).

    ``outputs[name] = (kind, row)``: an angle-type output is row · z, a rate row · ż, an acceleration-type
    one row · z̈; ``("sum", ((kind, row), ...), gains)`` is the sum of such terms plus gains · T (the inputs
    themselves: a bond torque from the vehicle's equilibrium at a station where an input acts).
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    constraint: np.ndarray
    force: np.ndarray
    outputs: dict[str, tuple[OutputKind, np.ndarray]]
    output_units: dict[str, str]
    coupled: CoupledModel = field(repr=False)

    @property
    def relaxation(self) -> tuple[tuple[float, np.ndarray], ...]:
        """The Maxwell branches (τ_i, stiffness per coordinate) of a prony model; empty otherwise."""
        return self.coupled.relaxation


def second_order_model(
    system: PropellantVehicle,
    assumption: Assumption,
    signals: Signals,
    damping: Damping,
    *,
    basis: Basis = DEFAULT_BASIS,
    propellant_modes: int | None = None,
    vehicle_modes_count: int | None = None,
) -> SecondOrderModel:
    """The damped second-order model in component coordinates, before the constraint is eliminated."""
    index = system.vehicle.index
    for name, station in signals.inputs.items():
        if station not in index:
            raise InputError("vehicle.input_station", f"input {name}: unknown station {station!r}")
    model = assemble(
        system,
        assumption,
        basis,
        propellant_modes=propellant_modes,
        vehicle_modes_count=vehicle_modes_count,
        damping=damping,
    )
    attach = model.vehicle[index[system.attachments[0].station]]
    force = np.stack([model.vehicle[index[s]] for s in signals.inputs.values()], axis=1)
    at_input = force[:, 0]
    rows: dict[str, tuple[OutputKind, np.ndarray]] = {
        "attach_angle": ("angle", attach),
        "attach_rate": ("rate", attach),
        "attach_accel": ("accel", attach),
        signals.input_angle: ("angle", at_input),
        "twist": ("angle", attach - at_input),
        "propellant_interface_torque": ("accel", model.propellant_momentum),
    }
    for s in model.slices:
        rows[slice_output("propellant_twist", s.station)] = ("angle", s.twist)
        torque = _bond_torque(s, signals)
        rows[slice_output("propellant_interface_torque", s.station)] = torque
        rows[slice_output("propellant_interface_shear_stress", s.station)] = _scaled(
            torque, 1.0 / s.bond_area_moment
        )
    for port in signals.output_ports:
        row = model.vehicle[index[port.stations[0]]]
        if port.quantity == "twist":
            rows[port.name] = ("angle", row - model.vehicle[index[port.stations[1]]])
        else:
            rows[port.name] = (port.quantity, row)
    units = output_units(signals, system)
    outputs = {name: rows[name] for name in units}
    return SecondOrderModel(
        model.mass, model.stiffness, model.damping, model.constraint, force, outputs, units, model
    )


def branch_factor(k_branch: np.ndarray) -> np.ndarray:
    """F with Fᵀ F = K for a Maxwell branch's stiffness: a vector (diagonal: one row per coordinate it acts
    on, sqrt(k_j) there) or a symmetric positive semi-definite matrix (one row per nonzero eigenvalue)."""
    if k_branch.ndim == 1:
        acting = np.flatnonzero(k_branch)
        return np.sqrt(k_branch[acting])[:, None] * np.eye(k_branch.size)[acting]
    lam, vectors = np.linalg.eigh(0.5 * (k_branch + k_branch.T))
    keep = lam > 1e-12 * max(lam.max(), 0.0)
    return np.sqrt(lam[keep])[:, None] * vectors[:, keep].T


def _bond_torque(s, signals: Signals) -> tuple:
    """The torque through one bond: a slice's momentum rate, or, on the continuum grain, the vehicle
    equilibrium at its station: the torques applied there minus the station's inertia, damping and spring
    forces (a ``sum`` output: terms of each kind and a gain per input)."""
    if s.reaction is None:
        return ("accel", s.momentum)
    a, c, k = s.reaction
    gains = np.array([1.0 if station == s.station else 0.0 for station in signals.inputs.values()])
    return ("sum", (("accel", -a), ("rate", -c), ("angle", -k)), gains)


def _scaled(output: tuple, factor: float) -> tuple:
    if output[0] != "sum":
        return (output[0], output[1] * factor)
    return ("sum", tuple((kind, row * factor) for kind, row in output[1]), output[2] * factor)


def feedthrough(model: SecondOrderModel) -> np.ndarray:
    """z̈ for a unit torque at each input with the states at rest: M z̈ + Gᵀ μ = F, G z̈ = 0 (a column each).

    Solved only on the coordinates that the input reaches through the mass matrix and the bond (a
    connected component of their sparsity graph); every other entry is exactly zero, so outputs at
    stations the input does not act on have no feedthrough at all, not a round-off one.
    """
    n, n_c = model.mass.shape[0], model.constraint.shape[0]
    saddle = np.zeros((n + n_c, n + n_c))
    saddle[:n, :n] = model.mass
    saddle[:n, n:] = model.constraint.T
    saddle[n:, :n] = model.constraint
    _, label = csgraph.connected_components(saddle != 0.0, directed=False)
    out = np.zeros((n, model.force.shape[1]))
    for j, column in enumerate(model.force.T):
        rhs = np.concatenate([column, np.zeros(n_c)])
        reached = np.isin(label, np.unique(label[rhs != 0.0]))
        x = np.zeros(n + n_c)
        x[reached] = linalg.solve(saddle[np.ix_(reached, reached)], rhs[reached])
        out[:, j] = x[:n]
    return out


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
        Undamped system frequencies of the modes kept [rad/s], the rigid roll (0) first even where the
        model excludes it.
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
    basis: Basis = DEFAULT_BASIS,
    propellant_modes: int | None = None,
    vehicle_modes_count: int | None = None,
    max_modes: int | None = None,
    cutoff_hz: float | None = None,
    rigid_roll: str = "keep",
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
    basis : {"fixed-interface", "free-free"}
        The propellant's component basis (:func:`modal_model.assembly.assemble`).
    propellant_modes, vehicle_modes_count : int, optional
        Component modes (defaults as in :func:`modal_model.assembly.assemble`).
    max_modes : int, optional
        Keep only the lowest `max_modes` system modes (rigid roll included; >= 1).
    cutoff_hz : float, optional
        Keep only system modes with f <= cutoff_hz (the rigid roll is always kept).
    rigid_roll : {"keep", "exclude"}
        "exclude" leaves the rigid roll out, for a host that integrates the rigid-body roll itself
        (inertia-relief form): the modes are the elastic ones, whose modal forces are the applied torque's
        self-equilibrated part; angles, rates and accelerations are deformations relative to the rigid roll;
        loads (bond torques and stresses) stay the physical ones, their rigid-acceleration part
        (J_slice T / J_total) a direct feedthrough. Full = excluded + rigid roll (tested).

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
        basis=basis,
        propellant_modes=propellant_modes,
        vehicle_modes_count=vehicle_modes_count,
    )
    settings = model.coupled.settings | {"input_station": signals.input_station}
    if signals.input_ports or signals.output_ports:
        settings |= {
            "input_ports": {p.name: p.station for p in signals.input_ports},
            "output_ports": {p.name: [p.quantity, *p.stations] for p in signals.output_ports},
        }
    return reduce(
        model,
        signals,
        assumption,
        damping,
        settings | {"rigid_roll": rigid_roll},
        max_modes=max_modes,
        cutoff_hz=cutoff_hz,
        rigid_roll=rigid_roll,
    )


def reduce(
    model: SecondOrderModel,
    signals: Signals,
    assumption: str,
    damping: Damping,
    settings: dict,
    *,
    max_modes: int | None = None,
    cutoff_hz: float | None = None,
    rigid_roll: str = "keep",
) -> TorsionStateSpace:
    """Steps 2-4 of the module docstring: eliminate the bond, undamped system modes, A, B, C, D."""
    if rigid_roll not in RIGID_ROLL:
        raise InputError("--rigid-roll", f"must be one of {', '.join(RIGID_ROLL)}; got {rigid_roll!r}")
    omega, shapes = undamped_modes(model)
    keep = np.ones(omega.size, dtype=bool)
    if max_modes is not None:
        if isinstance(max_modes, bool) or not isinstance(max_modes, int | np.integer) or max_modes < 1:
            raise InputError("modes", f"truncation must keep at least 1 mode; got {max_modes!r}")
        keep[int(max_modes) :] = False
    if cutoff_hz is not None:
        if not np.isfinite(cutoff_hz) or cutoff_hz <= 0.0:
            raise InputError("cutoff", f"must be a frequency > 0 Hz; got {cutoff_hz!r}")
        keep &= (omega / (2 * np.pi) <= cutoff_hz) | (np.arange(omega.size) == 0)
    # The rigid roll's acceleration under the input, in component coordinates (shapes are mass-normalized).
    rigid_accel = np.outer(shapes[0], shapes[0] @ model.force)  # (coordinates, inputs)
    all_elastic = keep[1:].all()
    if rigid_roll == "exclude":
        keep[0] = False
    rigid = bool(keep[0])
    t = shapes[keep].T  # component coordinates per modal coordinate
    omega = omega[keep]
    n = omega.size
    c_modal = t.T @ model.damping @ t
    # The rigid roll carries no damping (no strain rate, no relative rotation); only round-off in its
    # eigenvector (up to 1e-9) leaves entries here. Zeroing them keeps the double integrator exactly
    # decoupled, which the FMU's modal stepping relies on.
    if rigid:
        c_modal[0, :] = 0.0
        c_modal[:, 0] = 0.0
    f_modal = t.T @ model.force
    # Balanced modal states x = [ω u (u for the rigid roll); u̇]: A = [[0, Ω'], [−Ω, −C̃]] with Ω' = Ω except
    # 1 for the rigid roll. Entries stay of order ω instead of ω², which keeps the matrix exponential of the
    # FMU and any importer's integrator well conditioned.
    scale = np.where(omega > 0.0, omega, 1.0)
    # ü = −Ω (ω u) − C̃ u̇ − Σ_i Eᵢᵀ (Eᵢ u − βᵢ) + f̃ T  and  τᵢ β̇ᵢ = Eᵢ u − βᵢ  for the Maxwell branches of a
    # prony model: Eᵢ = sqrt(kᵢ) (rows of the coordinates the branch acts on) times t, βᵢ = sqrt(kᵢ) bᵢ, so
    # the internal states carry the units of the modal ones and the branch forces stay symmetric.
    couplings = []
    for tau, k_branch in model.relaxation:
        e = branch_factor(k_branch) @ t  # Eᵢ, per u
        if rigid:
            e[:, 0] = 0.0  # the rigid roll strains nothing (round-off otherwise, as for the damping)
        couplings.append((tau, e))
    n_b = sum(e.shape[0] for _, e in couplings)
    acc_x = -np.diag(omega) - sum((e.T @ e) / scale[None, :] for _, e in couplings)  # per ω u
    acc_beta = np.hstack([e.T for _, e in couplings]) if couplings else np.zeros((n, 0))
    a = np.zeros((2 * n + n_b, 2 * n + n_b))
    a[:n, n : 2 * n] = np.diag(scale)
    a[n : 2 * n, :n] = acc_x
    a[n : 2 * n, n : 2 * n] = -c_modal
    a[n : 2 * n, 2 * n :] = acc_beta
    start = 2 * n
    for tau, e in couplings:
        rows = slice(start, start + e.shape[0])
        a[rows, :n] = e / scale[None, :] / tau
        a[rows, rows] = -np.eye(e.shape[0]) / tau
        start += e.shape[0]
    b = np.vstack([np.zeros((n, f_modal.shape[1])), f_modal, np.zeros((n_b, f_modal.shape[1]))])
    # The elastic modes' feedthrough: untruncated, the exact one from the structure less the rigid roll's;
    # truncated, the kept modes' own sum. Motions take the rigid roll's part where it is kept; loads always
    # (a bond torque is physical, whoever integrates the rigid roll).
    elastic = t[:, 1:] @ f_modal[1:] if rigid else t @ f_modal
    elastic_accel = feedthrough(model) - rigid_accel if all_elastic else elastic
    c_rows, d_rows = [], []

    def output_row(kind: str, row: np.ndarray, static_accel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r = row @ t
        if kind == "angle":
            return np.concatenate([r / scale, np.zeros(n + n_b)]), np.zeros(b.shape[1])
        if kind == "rate":
            return np.concatenate([np.zeros(n), r, np.zeros(n_b)]), np.zeros(b.shape[1])
        return np.concatenate([r @ acc_x, -r @ c_modal, r @ acc_beta]), row @ static_accel

    for name, output in model.outputs.items():
        load = model.output_units[name] in ("N*m", "Pa")
        static_accel = elastic_accel + rigid_accel if (rigid or load) else elastic_accel
        if output[0] == "sum":
            parts = [output_row(kind, row, static_accel) for kind, row in output[1]]
            c_rows.append(sum(p[0] for p in parts))
            d_rows.append(sum(p[1] for p in parts) + output[2])
        else:
            c_row, d_row = output_row(output[0], output[1], static_accel)
            c_rows.append(c_row)
            d_rows.append(d_row)
    units = model.output_units
    first = 0 if rigid else 1  # state names keep the system mode numbers
    state_units = {
        f"mode{k + first}_x": "kg^0.5*m*rad/s" if omega[k] > 0 else "kg^0.5*m*rad" for k in range(n)
    } | {f"mode{k + first}_v": "kg^0.5*m*rad/s" for k in range(n)}
    for i, (_, e) in enumerate(couplings):
        state_units |= {f"relax{i}_{j}": "kg^0.5*m*rad/s" for j in range(e.shape[0])}
    ss = control.ss(
        a,
        b,
        np.array(c_rows),
        np.array(d_rows),
        inputs=list(signals.inputs),
        outputs=list(units),
        states=list(state_units),
        name=f"lvtorsion_{assumption}",
    )
    settings = settings | {"system_modes_kept": n, "max_modes": max_modes, "cutoff_hz": cutoff_hz}
    frequencies = omega if rigid else np.concatenate([[0.0], omega])  # omega[0]: the rigid roll, always
    return TorsionStateSpace(
        ss,
        dict.fromkeys(signals.inputs, "N*m"),
        units,
        state_units,
        frequencies,
        assumption,
        damping,
        settings,
        model,
    )
