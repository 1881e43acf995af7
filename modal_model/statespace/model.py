"""State-space torsion model of the coupled system, with optional damping.

Construction:

1. The coupled model in component coordinates z (:mod:`modal_model.coupled.assembly`): mass, stiffness and
   damping matrices, the free-free bond G z = 0 where that basis is used, output rows
   (:mod:`modal_model.statespace.outputs`).
2. z = Z y with Z an orthonormal null-space basis of G (the identity without a constraint).
3. The undamped modes of (Zᵀ K Z, Zᵀ M Z), mass-normalized: y = Φ u, so that M̃ = I, K̃ = diag(ω²) and
   C̃ = Φᵀ Zᵀ C Z Φ, a full matrix: non-proportional damping is kept exactly.
4. Balanced modal states x = [ω u (u for the rigid roll); u̇]: ẋ = A x + B T with
   A = [[0, Ω'], [−Ω, −C̃]] (Ω' = Ω with 1 for the rigid roll), B = [0; Φᵀ Zᵀ f]; a law's Maxwell branches
   add internal states.
5. Optionally (the default of every command), balanced truncation of the elastic part with the rigid roll
   kept exactly (:mod:`modal_model.statespace.reduction`).

The free-free rigid roll stays in the model as a double integrator (ω = 0, undamped): angle outputs are
absolute (inertial) rotations and grow under a net torque; twists are relative and stay bounded.

Signals (names are a contract shared with the FMU): the input ``<name>_torque`` [N·m] at the input
station, the port inputs after it (B and D have one column per input); the outputs of
:func:`modal_model.statespace.outputs.model_outputs`.

The bond torque of a slice is the rate of change of its angular momentum H = 2π l δ ∫ r² ρ̇ dr, an
acceleration-type output. Accelerations feed through: D = r · z̈ for a unit torque with the states at rest,
solved from the mass matrix itself (and the bond) on the part of the structure the input reaches, so D is
exactly zero where no input acts at the output's station.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
from scipy import linalg

if TYPE_CHECKING:  # python-control (and through it matplotlib) loads where a model is first used
    import control

from ..coupled.assembly import CoupledModel, assemble, undamped_modes
from ..coupled.damping import Damping
from ..coupled.system import DEFAULT_BASIS, Basis, PropellantVehicle
from ..errors import InputError
from ..propellant.laws import PropellantLaw
from .modal_pieces import ModalPieces
from .outputs import Output, Rows, model_outputs
from .ports import Signals
from .sections import vehicle_sections
from .zoh import ZohStepper

OutputKind = Literal["angle", "rate", "accel"]

#: ``keep``: the rigid roll in the model (default); ``exclude``: the elastic part only.
RIGID_ROLL = ("keep", "exclude")


@dataclass(frozen=True, eq=False, kw_only=True)
class SecondOrderModel:
    """M z̈ + C ż + K z = F T subject to G z = 0, with output rows (result object, component coordinates).

    ``force`` F has one column per input torque T (:attr:`Signals.inputs` order); ``outputs`` the model's
    outputs in contract order with ``rows[name]`` their rows
    (:data:`modal_model.statespace.outputs.OutputRow`).
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    constraint: np.ndarray
    force: np.ndarray
    outputs: tuple[Output, ...]
    rows: dict[str, tuple]
    coupled: CoupledModel = field(repr=False)

    @property
    def output_units(self) -> dict[str, str]:
        return {o.name: o.unit for o in self.outputs}

    @property
    def relaxation(self) -> tuple[tuple[float, np.ndarray], ...]:
        """The Maxwell branches (τ_i, stiffness per coordinate) of a lossy law; empty otherwise."""
        return self.coupled.relaxation


#: Above this many stations a vehicle given with all its stations enters the state space as its modes below
#: ten times its eighth elastic frequency (at least 40) plus static shapes where forces enter: the balanced
#: reduction's cost grows with the cube of the states (a 2,000-grid stick to an FMU: 534 s, against 10 s).
MANY_STATIONS = 300


@functools.lru_cache(maxsize=4)
def _vehicle_mode_count(vehicle) -> int:
    """The modes of `vehicle` below ten times its eighth elastic frequency, at least 40 (one dense
    eigenvalue solve, kept: every law of a case asks for the same vehicle's)."""
    n = len(vehicle.stations)
    omega2 = linalg.eigh(vehicle.stiffness_matrix(), vehicle.mass_matrix(), eigvals_only=True)
    return min(n, max(40, int(np.sum(omega2 <= 100.0 * omega2[min(8, n - 1)]))))


def vehicle_basis(system: PropellantVehicle, signals: Signals, count: int | None):
    """The vehicle coordinates of the state space: `count` as given, or for a vehicle of more than
    :data:`MANY_STATIONS` stations given without one, a
    :class:`~modal_model.coupled.coupled_model.VehicleBasis`: its lowest modes up to ten times its eighth
    elastic frequency (at least 40) and the static shapes of a torque at each input and attachment station,
    which keep the quasi-static response there exact (docs/VALIDATION.md, section 14)."""
    from ..coupled.coupled_model import VehicleBasis

    loaded = system.rigid_vehicle()
    n = len(loaded.stations)
    if count is not None or n <= MANY_STATIONS:
        return count
    stations = (*signals.inputs.values(), *(a.station for a in system.attachments))
    return VehicleBasis(_vehicle_mode_count(loaded), tuple(stations))


def second_order_model(
    system: PropellantVehicle,
    assumption: str,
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
        vehicle_modes_count=(chosen := vehicle_basis(system, signals, vehicle_modes_count)),
        damping=damping,
    )
    if chosen is not vehicle_modes_count:  # said in every record: the model is not the one asked for
        note = (
            f"{chosen.modes} vehicle modes + static shapes at {', '.join(dict.fromkeys(chosen.static_at))} "
            f"(automatic above {MANY_STATIONS} stations; --vehicle-modes to choose)"
        )
        model = dataclasses.replace(model, settings=model.settings | {"vehicle_basis": note})
    force = np.stack([model.vehicle[index[s]] for s in signals.inputs.values()], axis=1)
    sections = vehicle_sections(system.vehicle, damping) if signals.section_torques else ()
    outputs = tuple(model_outputs(signals, [a.station for a in system.attachments], sections))
    context = Rows(model, signals, index)
    return SecondOrderModel(
        mass=model.mass,
        stiffness=model.stiffness,
        damping=model.damping,
        constraint=model.constraint,
        force=force,
        outputs=outputs,
        rows={o.name: o.row(context) for o in outputs},
        coupled=model,
    )


def branch_coupling(k_branch: np.ndarray, t: np.ndarray) -> np.ndarray:
    """E = F t for a Maxwell branch's stiffness K = Fᵀ F and the modes t. K a vector (diagonal): F has one row
    per coordinate it acts on, sqrt(k_j) there, so E is those rows of t scaled; K a symmetric positive
    semi-definite matrix: one row of F per nonzero eigenvalue."""
    if k_branch.ndim == 1:
        acting = np.flatnonzero(k_branch)
        return np.sqrt(k_branch[acting])[:, None] * t[acting]
    lam, vectors = np.linalg.eigh(0.5 * (k_branch + k_branch.T))
    keep = lam > 1e-12 * max(lam.max(), 0.0)
    return (np.sqrt(lam[keep])[:, None] * vectors[:, keep].T) @ t


def feedthrough(model: SecondOrderModel) -> np.ndarray:
    """z̈ for a unit torque at each input with the states at rest: M z̈ + Gᵀ μ = F, G z̈ = 0 (a column each).

    Entries at coordinates the input does not reach through the mass matrix and the bond are exactly zero,
    so outputs at stations the input does not act on have no feedthrough at all, not a round-off one: the
    matrix is block diagonal over those parts up to a permutation, and the LU with partial pivoting never
    mixes blocks (a row of another block has an exact zero in the pivot column, and its updates are
    products with exact zeros); tested.
    """
    n, n_c = model.mass.shape[0], model.constraint.shape[0]
    saddle = np.zeros((n + n_c, n + n_c))
    saddle[:n, :n] = model.mass
    saddle[:n, n:] = model.constraint.T
    saddle[n:, :n] = model.constraint
    rhs = np.vstack([model.force, np.zeros((n_c, model.force.shape[1]))])
    return linalg.solve(saddle, rhs, check_finite=False)[:n]


@dataclass(frozen=True, eq=False, kw_only=True)
class TorsionStateSpace:
    """A state-space torsion model of one case for one propellant law (result object).

    Attributes
    ----------
    system : control.StateSpace or callable
        The model, or what builds it on first use: a full modal model defers its first-order matrix (704 ×
        704 for the Atlas prony model), which a study's reduced route never needs (:attr:`ss`).
    input_units, output_units, state_units : dict
        Signal name -> unit string.
    omega : numpy.ndarray
        Undamped system frequencies of the full model's modes [rad/s], the rigid roll (0) first even where
        the model excludes it.
    law : PropellantLaw
    damping : Damping
    case, attach_station : str
        The identity: the case's name and the first attachment station (what ``attach_*`` outputs mean).
    outputs : tuple of Output
        The outputs in contract order (:mod:`modal_model.statespace.outputs`).
    settings : dict
        Everything that produced the model, as plain data (basis, modes, coupling model, rigid roll,
        ports, law data, reduction with its order and errors).
    coordinates : numpy.ndarray or None
        Z (component coordinates × states): z = Z x for angle-type quantities of the full modal model
        (complex modes, fields); None for a reduced model.
    second_order : SecondOrderModel
        The component-coordinate model it was reduced from (for verification).
    modal : ModalPieces or None
        The full modal model's blocks (structured solves); None for a reduced model.
    """

    system: control.StateSpace | Callable[[], control.StateSpace] = field(repr=False)
    input_units: dict[str, str]
    output_units: dict[str, str]
    state_units: dict[str, str]
    omega: np.ndarray
    law: PropellantLaw
    damping: Damping
    case: str = ""
    attach_station: str = ""
    outputs: tuple[Output, ...] = ()
    settings: dict = field(default_factory=dict)
    coordinates: np.ndarray | None = field(default=None, repr=False)
    second_order: SecondOrderModel | None = field(default=None, repr=False)
    modal: ModalPieces | None = field(default=None, repr=False)

    @functools.cached_property
    def ss(self) -> control.StateSpace:
        """The model as a control.StateSpace: continuous time, SI, named inputs, outputs and states."""
        import control

        return self.system if isinstance(self.system, control.StateSpace) else self.system()

    @property
    def assumption(self) -> str:
        return self.law.name

    @property
    def nstates(self) -> int:
        return int(self.ss.nstates)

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

    @functools.cached_property
    def _stepper(self) -> ZohStepper:
        return ZohStepper(*(self.arrays()[k] for k in "ABCD"))

    def stepper(self) -> ZohStepper:
        """The exact zero-order-hold stepper of this model (built once; :meth:`ZohStepper.simulate` starts
        from rest every call, so it is shared safely)."""
        return self._stepper

    def record(self) -> dict:
        """What produced the model, as plain data: case, law, damping applied, settings."""
        return {
            "case": self.case,
            "assumption": self.assumption,
            "attach_station": self.attach_station,
            "law": self.law.describe(),
            "damping": self.damping.describe(self.law),
            "states": self.nstates,
            **self.settings,
        }


def to_statespace(
    system: PropellantVehicle,
    assumption: str,
    signals: Signals,
    damping: Damping,
    *,
    basis: Basis = DEFAULT_BASIS,
    propellant_modes: int | None = None,
    vehicle_modes_count: int | None = None,
    rigid_roll: str = "keep",
    case: str = "",
) -> TorsionStateSpace:
    """The full (unreduced) continuous-time state-space model of the coupled system.

    Parameters
    ----------
    system : PropellantVehicle
    assumption : str
        The propellant law (:func:`modal_model.propellant.laws.law_names`).
    signals : Signals
        Input station and signal names, ports.
    damping : Damping
        All-zero (:data:`modal_model.coupled.damping.UNDAMPED`) gives the report's undamped system.
    basis : {"fixed-interface", "free-free"}
        The propellant's component basis (:func:`modal_model.coupled.assembly.assemble`).
    propellant_modes, vehicle_modes_count : int, optional
        Component modes (defaults as in :func:`modal_model.coupled.assembly.assemble`).
    rigid_roll : {"keep", "exclude"}
        "exclude" leaves the rigid roll out, for a host that integrates the rigid-body roll itself
        (inertia-relief form): the modes are the elastic ones, whose modal forces are the applied torque's
        self-equilibrated part; angles, rates and accelerations are deformations relative to the rigid roll;
        loads (bond torques and stresses) stay the physical ones, their rigid-acceleration part
        (J_slice T / J_total) a direct feedthrough. Full = excluded + rigid roll (tested).
    case : str
        The case's name (the model's identity).

    Returns
    -------
    TorsionStateSpace
        2 states per mode: ``mode<k>_x`` = ω_k u_k (u_0 for the rigid roll) and ``mode<k>_v`` = u̇_k, then
        the Maxwell branches' ``relax<i>_<j>``.
    """
    if rigid_roll not in RIGID_ROLL:
        raise InputError("rigid_roll", f"must be one of {', '.join(RIGID_ROLL)}; got {rigid_roll!r}")
    model = second_order_model(
        system,
        assumption,
        signals,
        damping,
        basis=basis,
        propellant_modes=propellant_modes,
        vehicle_modes_count=vehicle_modes_count,
    )
    settings = {
        "coupling_model": system.coupling_model,
        **model.coupled.settings,
        "input_station": signals.input_station,
        "rigid_roll": rigid_roll,
    }
    if signals.input_ports or signals.output_ports:
        settings |= {
            "input_ports": {p.name: p.station for p in signals.input_ports},
            "output_ports": {p.name: [p.quantity, *p.stations] for p in signals.output_ports},
        }
    return modal_statespace(
        model,
        signals,
        damping,
        settings,
        rigid_roll=rigid_roll,
        case=case,
        attach=signals.attachment or system.attachments[0].station,
    )


@dataclass(frozen=True, eq=False)
class ModalBasis:
    """The coordinates of a modal state space: z = t u (rigid roll first, where kept), each coordinate's
    scaling ω (1 for the rigid roll), whether the rigid roll is kept, and the undamped frequencies."""

    t: np.ndarray
    scale: np.ndarray
    rigid: bool
    omega: np.ndarray


def modal_basis(model: SecondOrderModel) -> ModalBasis:
    """The model's own undamped modes, mass-normalized (step 3 of the module docstring), the rigid roll
    first."""
    omega, shapes = undamped_modes(model)
    return ModalBasis(shapes.T, np.where(omega > 0.0, omega, 1.0), True, omega)


def modal_statespace(
    model: SecondOrderModel,
    signals: Signals,
    damping: Damping,
    settings: dict,
    *,
    rigid_roll: str = "keep",
    case: str = "",
    attach: str = "",
) -> TorsionStateSpace:
    """Steps 2-4 of the module docstring: eliminate the bond, undamped system modes, A, B, C, D.

    Long because A, B, C and D come from the same modal blocks in one pass (an acceleration output needs the
    rows of the dynamics).
    """
    own = modal_basis(model)
    shapes = own.t  # every mode, the rigid roll's too: the condensed resolvent needs it
    rigid_accel = np.outer(own.t[:, 0], own.t[:, 0] @ model.force)  # the rigid roll's, (coordinates, inputs)
    if rigid_roll == "exclude":
        own = ModalBasis(own.t[:, 1:], own.scale[1:], False, own.omega)
    t, scale, rigid = own.t, own.scale, own.rigid
    n = scale.size
    c_modal = t.T @ model.damping @ t
    # The rigid roll carries no damping (no strain rate, no relative rotation); only round-off in its
    # eigenvector (up to 1e-9) leaves entries here. Zeroing them keeps the double integrator exactly
    # decoupled, which the FMU's modal stepping relies on.
    if rigid:
        c_modal[0, :] = 0.0
        c_modal[:, 0] = 0.0
    f_modal = t.T @ model.force
    # Balanced modal states x = [ω u (u for the rigid roll); u̇]: A = [[0, Ω'], [−Ω, −C̃]] with Ω' = Ω except
    # 1 for the rigid roll (in the model's own modes, M̃ = I, K̃ = Ω²). Entries stay of order ω instead of
    # ω², which keeps the matrix exponential of the FMU and any importer's integrator well conditioned.
    # M̃ ü = −K̃ u − C̃ u̇ − Σ_i Eᵢᵀ (Eᵢ u − βᵢ) + f̃ T  and  τᵢ β̇ᵢ = Eᵢ u − βᵢ  for the Maxwell branches of a
    # lossy law: Eᵢ = sqrt(kᵢ) (rows of the coordinates the branch acts on) times t, βᵢ = sqrt(kᵢ) bᵢ, so
    # the internal states carry the units of the modal ones and the branch forces stay symmetric.
    couplings = []
    for tau, k_branch in model.relaxation:
        e = branch_coupling(k_branch, t)  # Eᵢ, per u
        if rigid:
            e[:, 0] = 0.0  # the rigid roll strains nothing (round-off otherwise, as for the damping)
        couplings.append((tau, e))
    n_b = sum(e.shape[0] for _, e in couplings)
    kept = own.omega if rigid else own.omega[1:]
    beta = np.hstack([e.T for _, e in couplings]) if couplings else np.zeros((n, 0))
    relax = (beta @ beta.T) / scale[None, :]  # Σ Eᵢᵀ Eᵢ / ω, one product over every branch
    acc_x, acc_v, acc_beta = -np.diag(kept) - relax, -c_modal, beta
    n_u = f_modal.shape[1]
    # The elastic modes' feedthrough: the exact one from the structure less the rigid roll's. Motions take
    # the rigid roll's part where it is kept; loads always (a bond torque is physical, whoever integrates
    # the rigid roll).
    elastic_accel = feedthrough(model) - rigid_accel

    def output_row(kind: str, row: np.ndarray, static_accel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r = row @ t
        if kind == "angle":
            return np.concatenate([r / scale, np.zeros(n + n_b)]), np.zeros(n_u)
        if kind == "rate":
            return np.concatenate([np.zeros(n), r, np.zeros(n_b)]), np.zeros(n_u)
        return np.concatenate([r @ acc_x, r @ acc_v, r @ acc_beta]), row @ static_accel

    c_rows, d_rows = [], []
    for o in model.outputs:
        output = model.rows[o.name]
        static_accel = elastic_accel + rigid_accel if (rigid or o.load) else elastic_accel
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
        f"mode{k + first}_x": "kg^0.5·m·rad/s" if kept[k] > 0 else "kg^0.5·m·rad" for k in range(n)
    } | {f"mode{k + first}_v": "kg^0.5·m·rad/s" for k in range(n)}
    for i, (_, e) in enumerate(couplings):
        state_units |= {f"relax{i}_{j}": "kg^0.5·m·rad/s" for j in range(e.shape[0])}
    coordinates = np.hstack([t / scale[None, :], np.zeros((t.shape[0], n + n_b))])  # z = t u = t (x / ω)
    c, d = np.array(c_rows), np.array(d_rows)
    pieces = ModalPieces(kept, scale, c_modal, f_modal, tuple(couplings), rigid, c, d, model, shapes)

    @functools.cache  # shared by the model's copies (settings added, ...)
    def system() -> control.StateSpace:
        import control

        return control.ss(
            pieces.first_order(),
            pieces.input_matrix(),
            pieces.c,
            pieces.d,
            inputs=list(signals.inputs),
            outputs=list(units),
            states=list(state_units),
            name=f"lvtorsion_{model.coupled.assumption}",
        )

    frequencies = own.omega  # [0]: the rigid roll, always
    return TorsionStateSpace(
        system=system,
        input_units=dict.fromkeys(signals.inputs, "N·m"),
        output_units=units,
        state_units=state_units,
        omega=frequencies,
        law=model.coupled.law,
        damping=damping,
        case=case,
        attach_station=attach,
        outputs=model.outputs,
        settings=settings | {"full_states": 2 * n + n_b},
        coordinates=coordinates,
        second_order=model,
        modal=pieces,
    )
