"""The coupled propellant–vehicle model in component coordinates, for each basis and assumption.

Coordinates z = [vehicle coordinates c; the modal coordinates of each slice]. The station rotations are
θ = T_v c, with T_v the identity (all stations, the default: the lumped vehicle itself) or the lowest
free-free vehicle modes (``vehicle_modes_count``).

* **fixed-interface** (Craig–Bampton, the default): a slice bonded at radius a deflects as
  ρ(r) = r θ_s + Σ a_n p_n(r): its rigid rotation with the bond face (the static constraint mode: it
  carries no strain) plus the exact shear modes with the bonded face pinned and the other face free
  (free-pinned for a case bond, pinned-free for a bore bond). The bond holds by construction; the slice
  adds its polar inertia J_p to its station and the mass couplings L_n = 2π l δ ∫ r² p_n dr between θ_s
  and a_n (kinetic energy ½ J_p θ̇_s² + θ̇_s Σ L_n ȧ_n + ½ Σ M_n ȧ_n²); strain energy ½ Σ M_n ω_n² a_n².
  The vehicle modes, where truncated, are those of the vehicle with the propellant's rigid inertia.
* **free-free** (the report, ch. III): the vehicle coordinates c (its stations, or the bare vehicle's
  lowest modes where truncated) and each slice in its free-free shear modes q_n = a_n / R0 (generalized
  inertia M_Fn R0², eq 3-49), the bond a constraint G z = 0 (eqs 3-24, 3-25, 3-46). The one
  construction of the report's synthesis: its primal and Lagrange solutions
  (:mod:`modal_model.coupled.coupling`) and the state space all take it from here.
* **rigid**: no propellant coordinates; each slice's J_p lumped at its station.
* **continuum** (``coupling_model = "continuum"``, :mod:`modal_model.grain.continuum`): the grain as one
  axisymmetric body bonded along the case, in Craig–Bampton coordinates: the station rotations of the
  attachment stations (its constraint modes carry the grain's inertia and its static station-to-station
  stiffness, which is no longer zero: the case twists along the bond) plus fixed-interface modes with one
  residual vector per station. Per-station bond torques come from the vehicle side of the equilibrium.

The propellant law (:mod:`modal_model.propellant.laws`) enters through each mode's stiffness, the static
block's modulus and its Maxwell branches (the quasi-elastic law, eq 2-39, gives each mode its own frequency,
in either basis). Damping (:mod:`modal_model.coupled.damping`): the vehicle's as one physical matrix on the
stations, the propellant's per mode or as a matrix on the grain.

Each of these is a coupling kind (:mod:`modal_model.coupled.kinds`): the slices' in
:mod:`modal_model.coupled.slices`, the grain's in :mod:`modal_model.coupled.grain_coupling`; :func:`assemble`
looks the kind up and asks it for the deformable or the rigid law's model.
"""

from __future__ import annotations

from ..grain.continuum import RADIAL_ELEMENTS
from . import grain_coupling, slices  # noqa: F401  (each registers its kinds)
from .coupled_model import CoupledModel, undamped_modes
from .damping import UNDAMPED, Damping
from .kinds import AssemblyOptions, coupling_kind
from .system import Basis, PropellantVehicle, check_basis

__all__ = ["CoupledModel", "assemble", "undamped_modes"]


def assemble(
    system: PropellantVehicle,
    assumption: str,
    basis: Basis = "fixed-interface",
    *,
    propellant_modes: int | None = None,
    vehicle_modes_count: int | None = None,
    damping: Damping | None = None,
    residual: bool = True,
    grain_radial_elements: int = RADIAL_ELEMENTS,
    stress_constraint: bool = False,
) -> CoupledModel:
    """The coupled model of `system` for one propellant law in one basis.

    Parameters
    ----------
    system : PropellantVehicle
    assumption : str
        The propellant law's name (:func:`modal_model.propellant.laws.law_names`): its stiffness per mode, its
        static modulus and its Maxwell branches (:attr:`CoupledModel.relaxation`); a law with its own loss
        takes no [damping] propellant setting.
    basis : {"fixed-interface", "free-free"}
        The propellant's component basis (the rigid law has none: the basis is only recorded).
    propellant_modes : int, optional
        Shear modes per slice (default :data:`modal_model.coupled.system.DEFAULT_PROPELLANT_MODES` of the
        basis).
    vehicle_modes_count : int, optional
        Vehicle coordinates: default all (the lumped vehicle exactly), else its lowest modes.
    damping : Damping, optional
        Default: undamped.
    residual : bool
        Fixed-interface basis: add each slice's residual inertia vector (default; False gives the plain
        Craig–Bampton basis, for the convergence study).
    grain_radial_elements : int
        The continuum grain's mesh: elements across the wall (the mesh-convergence study).
    stress_constraint : bool
        Free-free basis only: add the report's stress-continuity rows (for comparison; see
        :mod:`modal_model.coupled.coupling`).

    Returns
    -------
    CoupledModel
    """
    law = system.law(assumption)
    basis = check_basis(basis)
    kind = coupling_kind(system.coupling_model, basis)
    damping = UNDAMPED if damping is None else damping
    damping.check(law, basis, system.coupling_model)
    options = AssemblyOptions(
        basis=basis,
        propellant_modes=propellant_modes,
        vehicle_modes=vehicle_modes_count,
        residual=residual,
        grain_radial_elements=grain_radial_elements,
        stress_constraint=stress_constraint,
    )
    build = kind.deformable if law.deformable else kind.rigid
    return build(system, law, damping, options)
