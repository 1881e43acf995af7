"""Text and JSON renderings of propellant shear modes (``lvtorsion propellant``)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from modal_model import Case, InputError, ShearModes, asymptotic_shear_modes, shear_modes
from modal_model.errors import require
from modal_model.propellant.prony import PronyMaterial, PronySeries


@dataclass(frozen=True, eq=False)
class PropellantModes:
    """Shear modes of a case's propellant for one model (result object).

    Attributes
    ----------
    case : Case
    assumption : str
        The propellant law.
    modes : ShearModes
        Elastic modes (shapes are shared by every law, eq 2-36).
    omega : numpy.ndarray
        Frequencies of the law [rad/s]: ω_e, or ω_v from eq 2-39.
    """

    case: Case
    assumption: str
    modes: ShearModes
    omega: np.ndarray


def propellant_modes(
    case: Case, assumption: str, n_modes: int, boundary: str, method: str
) -> PropellantModes:
    """The shear modes of the case's cylinder, at the frequencies of the law `assumption` (eq 2-39 for the
    quasi-elastic one); `method` "exact" (Bessel) or "asymptotic" (Appendix C).

    Parameters
    ----------
    case : Case
    assumption : str
    n_modes : int
    boundary : {"free-free", "free-pinned", "pinned-free"}
    method : {"exact", "asymptotic"}

    Returns
    -------
    PropellantModes
    """
    require(case, Case, "case", "a Case (load_case)")
    law = _law(case, assumption)
    solve = asymptotic_shear_modes if method == "asymptotic" else shear_modes
    modes = solve(case.propellant, n_modes, boundary)
    return PropellantModes(
        case, assumption, modes, law.mode_frequencies(modes.omega, case.propellant.shear_modulus)
    )


def _law(case: Case, assumption: str):
    laws = case.laws()
    if assumption not in laws:
        from modal_model.propellant.laws import law_class

        cls = law_class(assumption)
        raise InputError(
            "assumption", f"{assumption} needs {cls.needs}, which case {case.name!r} does not have"
        )
    law = laws[assumption]
    if not law.deformable:
        raise InputError("assumption", f"the {assumption} propellant has no shear modes")
    return law


def records(result: PropellantModes) -> list[dict]:
    """One dict per mode with the names of the JSON contract."""
    m = result.modes
    return [
        {
            "index": i,
            "lambda_per_m": float(m.eigenvalues[i]),
            "omega_rad_s": float(result.omega[i]),
            "omega_elastic_rad_s": float(m.omega[i]),
            "frequency_hz": float(result.omega[i] / (2.0 * np.pi)),
            "generalized_inertia_kg_m2": float(m.generalized_inertia[i]),
        }
        for i in range(m.n_modes)
    ]


def to_json(result: PropellantModes) -> str:
    """The ``--json`` object: case, boundary, model, method and the modes."""
    return json.dumps(
        {
            "case": result.case.name,
            "boundary": result.modes.boundary,
            "assumption": result.assumption,
            "method": result.modes.method,
            "modes": records(result),
        },
        indent=2,
    )


@dataclass(frozen=True, eq=False)
class GrainModes:
    """The continuum grain's modes with its bonded face held (result object).

    Attributes
    ----------
    case : Case
    assumption : str
    omega_elastic, omega : numpy.ndarray
        At G0, and of the law (eq 2-39 for the quasi-elastic one) [rad/s].
    labels : list
        (n, m) of each mode for a uniform bore (radial order n, axial half-waves m), else None.
    dofs : int
        Degrees of freedom of the FE mesh.
    coupling_model : str
        "continuum" (axisymmetric) or "solid" (3-D).
    characters : list
        Each mode's character: "torsional" (all of the continuum's), "radial/breathing", "axial", "other".
    """

    case: Case
    assumption: str
    omega_elastic: np.ndarray
    omega: np.ndarray
    labels: list
    dofs: int
    coupling_model: str = "continuum"
    characters: list = field(default_factory=list)
    shares: np.ndarray | None = None
    symmetry_class: str = "axisymmetric torsion (the continuum's only field)"
    accuracy: object = None


def grain_modes(case: Case, assumption: str, n_modes: int) -> GrainModes:
    """The grain's modes with its bonded face held, on the coupled model's mesh, at the law's frequencies
    (the continuum's or the solid's, as the case's coupling model says). The solid's are its reduction's
    (the same mesh, cache and error estimate as the coupled model's).

    Parameters
    ----------
    case : Case
        With a continuum or solid grain.
    assumption : str
    n_modes : int

    Returns
    -------
    GrainModes
    """
    require(case, Case, "case", "a Case (load_case)")
    from modal_model.coupled.grain_coupling import grain_reduction
    from modal_model.grain.continuum import fixed_face_modes, grain_mesh, mode_labels
    from modal_model.grain.solid_fields import energy_shares, mode_characters

    law = _law(case, assumption)
    system = case.require_system()
    grain = system.grain()
    shares, accuracy, symmetry = None, None, GrainModes.symmetry_class
    if system.coupling_model == "solid":
        settings = system.solid_settings()
        red = grain_reduction(system, n_modes)
        fe, accuracy = red.fe, red.accuracy
        omega = red.omega[:n_modes]
        shapes = red.basis[:, red.n_stations : red.n_stations + n_modes]
        shares, characters = energy_shares(fe, shapes), mode_characters(fe, shapes)
        labels = _circle_labels(system, omega, characters) if settings.bore.circular else [None] * len(omega)
        symmetry = _symmetry_class(fe)
    else:
        fe = grain_mesh(grain, breaks=system.grain_station_x())
        omega, _ = fixed_face_modes(fe, n_modes)
        labels, characters = mode_labels(grain, omega), ["torsional"] * len(omega)
    shown = law.mode_frequencies(omega, case.propellant.shear_modulus)
    return GrainModes(case, assumption, omega, shown, labels, fe.n_dofs, system.coupling_model, characters,
                      shares, symmetry, accuracy)  # fmt: skip


def _symmetry_class(fe) -> str:
    """Which of the solid's modes the list holds (the half-sector carries one symmetry class)."""
    if fe.sectors == 1:
        return "every mode of the whole cross-section (the bore has no mirror planes)"
    planes = fe.sectors // 2
    return (
        f"the torsion class only: antisymmetric about the bore's {planes} + {planes} mirror planes (a "
        f"{np.degrees(fe.half_angle):.4g}° half-sector); the grain's axial, breathing and bending modes are "
        "of other classes and not listed"
    )


def _circle_labels(system, omega: np.ndarray, characters: list[str]) -> list:
    """(n, m) of the torsional modes of a solid grain with a circular bore (its closed form)."""
    from modal_model.grain.continuum import BoreProfile, Grain, mode_labels

    c = system.propellant
    grain = Grain(c.outer_radius, BoreProfile.uniform(system.solid_settings().bore.section.radius, c.length),
                  c.density, c.shear_modulus)  # fmt: skip
    labels = mode_labels(grain, omega, tolerance=2e-3)
    return [label if kind == "torsional" else None for label, kind in zip(labels, characters, strict=True)]


def grain_records(result: GrainModes) -> list[dict]:
    """The same keys as :func:`records` where they apply (mass-normalized shapes: generalized inertia 1),
    plus the mode's (n, m), character, and for the solid its kinetic energy's shares by direction and, for
    the torsional modes the accuracy is about, their estimated relative error."""
    from modal_model.grain.solid_fields import DIRECTIONS

    estimated = {}
    if result.accuracy is not None:
        estimated = dict(zip(result.accuracy.modes.tolist(), result.accuracy.estimate.tolist(), strict=True))
    rows = []
    for i, label in enumerate(result.labels):
        row = {
            "index": i,
            "omega_rad_s": float(result.omega[i]),
            "omega_elastic_rad_s": float(result.omega_elastic[i]),
            "frequency_hz": float(result.omega[i] / (2.0 * np.pi)),
            "generalized_inertia_kg_m2": 1.0,
            "n": None if label is None else label[0],
            "m": None if label is None else label[1],
            "character": result.characters[i],
        }
        if result.shares is not None:
            row["kinetic_energy_shares"] = dict(zip(DIRECTIONS, result.shares[i].tolist(), strict=True))
        if i in estimated:
            row["estimated_relative_error"] = estimated[i]
        rows.append(row)
    return rows


def grain_to_json(result: GrainModes) -> str:
    solid = result.coupling_model == "solid"
    return json.dumps(
        {
            "case": result.case.name,
            "coupling_model": result.coupling_model,
            "boundary": "bonded face held, bore and ends free",
            "assumption": result.assumption,
            "fe_dofs": result.dofs,
            "symmetry_class": result.symmetry_class,
        }
        | ({"character_rule": _character_rule()} if solid else {})
        | ({"accuracy_estimate": result.accuracy.describe()} if result.accuracy is not None else {})
        | {"modes": grain_records(result)},
        indent=2,
    )


def _character_rule() -> str:
    from modal_model.grain.solid_fields import CHARACTER_SHARE

    return (
        f"a mode is named by the direction (circumferential: torsional, radial, axial) holding at least "
        f"{CHARACTER_SHARE:g} of its kinetic energy, else 'other'"
    )


def grain_to_table(result: GrainModes) -> str:
    solid = result.shares is not None
    lines = [
        f"{result.coupling_model.capitalize()} grain of {result.case.name}: modes with the bonded face held "
        f"({result.dofs} FE dofs, {result.assumption})",
        f"modes listed: {result.symmetry_class}",
    ]
    if result.accuracy is not None:
        a = result.accuracy
        mesh = a.mesh.describe()
        lines.append(
            f"mesh {mesh['radial_elements']} x {mesh['angular_elements']} x "
            f"{mesh['axial_elements_before_stations']} (radial x half-sector x axial) of {mesh['elements']}; "
            f"first {a.estimate.size} torsional frequencies' estimated error at most {a.largest:.2g} (asked "
            f"{a.requested:g}: {'reached' if a.reached else 'NOT reached'}; Richardson, two meshes)"
        )
    header = f"{'index':>5s} {'omega [rad/s]':>14s} {'f [Hz]':>10s} {'(n, m)':>8s}"
    header += f" {'KE share θ/r/x':>17s} {'est. error':>10s}" if solid else ""
    lines.append(header + "  character")
    for row in grain_records(result):
        label = "" if row["n"] is None else f"({row['n']}, {row['m']})"
        line = f"{row['index']:>5d} {row['omega_rad_s']:>14.4f} {row['frequency_hz']:>10.4f} {label:>8s}"
        if solid:
            share = "/".join(f"{v:.2f}" for v in row["kinetic_energy_shares"].values())
            error = row.get("estimated_relative_error")
            line += f" {share:>17s} {'' if error is None else f'{error:.1e}':>10s}"
        lines.append(f"{line}  {row['character']}")
    lines.append("(n: radial order, m: axial half-waves, for a uniform bore; shapes mass-normalized)")
    if solid:
        lines.append(f"(character: {_character_rule()})")
    return "\n".join(lines)


def to_table(result: PropellantModes) -> str:
    """A readable table with units in the header."""
    c = result.case.propellant
    m = result.modes
    lines = [
        f"Propellant shear modes: {result.case.name} ({result.case.title})",
        f"boundary {m.boundary} (inner-outer), model {result.assumption}, method {m.method}",
        f"R0 = {c.outer_radius:.5g} m, Ri = {c.inner_radius:.5g} m, l = {c.length:.5g} m, "
        f"density = {c.density:.5g} kg/m³, G0 = {c.shear_modulus:.5g} Pa",
        "",
    ]
    visco = result.assumption == "viscoelastic"
    header = f"{'index':>5} {'lambda [1/m]':>14} {'omega [rad/s]':>14}"
    header += f" {'omega_e [rad/s]':>16}" if visco else ""
    header += f" {'f [Hz]':>12} {'I_F [kg·m²]':>14}"
    lines.append(header)
    for row in records(result):
        line = f"{row['index']:>5d} {row['lambda_per_m']:>14.6f} {row['omega_rad_s']:>14.4f}"
        line += f" {row['omega_elastic_rad_s']:>16.4f}" if visco else ""
        line += f" {row['frequency_hz']:>12.4f} {row['generalized_inertia_kg_m2']:>14.6g}"
        lines.append(line)
    if m.boundary == "free-pinned":
        lines.append("(free-pinned shapes are normalized to 1 at Ri: they vanish at R0)")
    return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class PronyReport:
    """A case's Prony series at its temperature and what it implies over a band (result object).

    Attributes
    ----------
    case : Case
    series : PronySeries
        At the case's temperature.
    temperature_k : float or None
    shift : float
        The WLF shift factor a_T applied to the reference terms (1 without WLF).
    frequency_hz : numpy.ndarray
        The band shown (the fit's band, else 1 Hz to 3 kHz).
    """

    case: Case
    series: PronySeries
    temperature_k: float | None
    shift: float
    frequency_hz: np.ndarray

    @property
    def material(self) -> PronyMaterial:
        return self.case.materials.prony

    @property
    def modulus(self) -> np.ndarray:
        return self.series.complex_modulus(2.0 * np.pi * self.frequency_hz)


def prony_report(case: Case) -> PronyReport:
    """The Prony series of `case` at its temperature, or :class:`InputError` if it has none.

    Parameters
    ----------
    case : Case

    Returns
    -------
    PronyReport
    """
    require(case, Case, "case", "a Case (load_case)")
    material = case.materials.prony
    if material is None:
        raise InputError("assumption", f"case {case.name!r} has no [propellant.prony] section")
    series = material.at()
    shift = series.times[0] / material.reference.times[0]
    band = material.fit.band_hz if material.fit is not None else (1.0, 3000.0)
    return PronyReport(case, series, material.temperature, shift, np.geomspace(*band, 61))


def prony_records(report: PronyReport) -> dict:
    """The ``--json`` contract of ``lvtorsion propellant --model prony``."""
    material = report.material
    fit = material.fit
    g = report.modulus
    return {
        "case": report.case.name,
        "assumption": "prony",
        "temperature_k": report.temperature_k,
        "wlf_shift": report.shift,
        "long_term_modulus_pa": report.series.long_term_modulus,
        "glassy_modulus_pa": report.series.glassy_modulus,
        "terms": [
            {"modulus_pa": m, "time_s": t}
            for m, t in zip(report.series.moduli, report.series.times, strict=True)
        ],
        "fit": None
        if fit is None
        else {
            "source": fit.source,
            "band_hz": list(fit.band_hz),
            "storage_error": fit.storage_error,
            "loss_error": fit.loss_error,
        },
        "frequency_hz": [float(f) for f in report.frequency_hz],
        "storage_pa": [float(x) for x in g.real],
        "loss_pa": [float(x) for x in g.imag],
        "loss_factor": [float(x) for x in g.imag / g.real],
    }


def prony_table(report: PronyReport) -> str:
    """The readable form: terms, fit, and the loss factor across the band."""
    data = prony_records(report)
    g0 = report.case.propellant.shear_modulus
    lines = [
        f"Prony series: {report.case.name} ({report.case.title})",
        (
            f"temperature {report.temperature_k - 273.15:.1f} degC, WLF shift a_T = {report.shift:.4g}"
            if report.temperature_k is not None
            else "no temperature given (reference terms)"
        ),
        f"G_inf = {data['long_term_modulus_pa']:.5g} Pa ({data['long_term_modulus_pa'] / g0:.3f} G0), "
        f"glassy G_inf + sum g_i = {data['glassy_modulus_pa']:.5g} Pa "
        f"({data['glassy_modulus_pa'] / g0:.4g} G0)",
        "",
        f"{'term':>5} {'g_i [Pa]':>14} {'tau_i [s]':>14}",
    ]
    for k, term in enumerate(data["terms"]):
        lines.append(f"{k:>5} {term['modulus_pa']:>14.6g} {term['time_s']:>14.6g}")
    fit = data["fit"]
    if fit is not None:
        loss = "not fitted (no loss data)" if fit["loss_error"] is None else f"{fit['loss_error']:.2e}"
        lines += [
            "",
            f"fitted to {fit['source']} over {fit['band_hz'][0]:g} to {fit['band_hz'][1]:g} Hz: "
            f"max relative error storage {fit['storage_error']:.2e}, loss {loss}",
        ]
    tan = np.array(data["loss_factor"])
    lines += [
        f"loss factor tan(delta) = G''/G' over the band: {tan.min():.3g} to {tan.max():.3g}",
        "",
        f"{'f [Hz]':>10} {'G_storage [Pa]':>16} {'G_loss [Pa]':>14} {'tan(delta)':>11}",
    ]
    for i in range(0, len(data["frequency_hz"]), 10):
        lines.append(
            f"{data['frequency_hz'][i]:>10.4g} {data['storage_pa'][i]:>16.6g} {data['loss_pa'][i]:>14.6g} "
            f"{data['loss_factor'][i]:>11.3f}"
        )
    return "\n".join(lines)


def prony_json(report: PronyReport) -> str:
    return json.dumps(prony_records(report), indent=2)
