"""Tables and the figure of docs/VALIDATION.md section 9: the grain as a continuum against the slices.

    .venv/bin/python scripts/validate_continuum.py

FE convergence against the closed form, Craig–Bampton mode convergence, the Atlas system frequencies with
slices and with the continuum (mesh and mode convergence), what a tapered bore does, and the propellant twist
and bond stress along the grain at the chug frequency (docs/figures/continuum_twist_stress.png).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from modal_model import load_case
from modal_model.coupled.assembly import assemble, undamped_modes
from modal_model.grain.continuum import (
    BoreProfile,
    Grain,
    closed_form_modes,
    fixed_face_modes,
    grain_mesh,
)
from modal_model.models import FULL, torsion_model

FIGURE = Path(__file__).parents[1] / "docs" / "figures" / "continuum_twist_stress.png"
CHUG_HZ = 40.0
IN = 0.0254


def fe_convergence(case) -> None:
    c = case.propellant
    grain = Grain(c.outer_radius, BoreProfile.uniform(c.inner_radius, c.length), c.density, c.shear_modulus)
    exact, pairs = closed_form_modes(grain, 6, 40)
    print("| radial elements | FE dofs | max rel. error, first 10 modes | observed order |")
    print("|---|---|---|---|")
    last = None
    for radial in (2, 4, 8, 16, 32):
        fe = grain_mesh(grain, radial_elements=radial)
        omega, _ = fixed_face_modes(fe, 10)
        error = np.abs(omega / exact[:10] - 1).max()
        order = "" if last is None else f"{np.log2(last / error):.2f}"
        print(f"| {radial} | {fe.n_dofs} | {error:.2e} | {order} |")
        last = error
    print("modes (n, m):", ", ".join(f"{p}" for p in pairs[:10]))


def solve_harmonic(model, w: float) -> np.ndarray:
    """z of the component-coordinate model for a unit torque at the first input, frequency w [rad/s]."""
    k = model.stiffness - w**2 * model.mass + 1j * w * model.damping
    for tau, kb in model.relaxation:
        k = k + (np.diag(kb) if kb.ndim == 1 else kb) * 1j * w * tau / (1 + 1j * w * tau)
    return np.linalg.solve(k, model.force[:, 0])


def along_the_grain(case, assumption: str):
    """x [m], twist(x) (bore against bonded face) and the bond shear stress τ_rθ(R0, x) per unit booster
    torque at the chug frequency, from the FE field of the continuum model."""
    model = torsion_model(case.with_coupling_model("continuum"), assumption, FULL).second_order
    coupled = model.coupled
    fe, field = coupled.grain.fe, coupled.grain_field
    z = solve_harmonic(model, 2 * np.pi * CHUG_HZ)
    psi = field @ z
    grain = case.with_coupling_model("continuum").system.grain()
    x = np.linspace(0.0, grain.length, 200)
    r0, bore = grain.outer_radius, grain.bore(x)
    ones = np.ones(x.size)
    h = 1e-3 * (r0 - bore.max())
    points = [np.vstack([x, r]) for r in (bore, r0 * ones, (r0 - h) * ones, (r0 - 2 * h) * ones)]
    values = [fe.basis.probes(p) @ psi for p in points]
    twist = values[0] - values[1]
    dpsi_dr = (3 * values[1] - 4 * values[2] + values[3]) / (2 * h)  # exact for P2 along a line in an element
    # τ_rθ = G* γ_rθ: the elastic modulus, or the causal material's complex modulus at the chug frequency
    w = 2 * np.pi * CHUG_HZ
    modulus = (
        case.system.prony.complex_modulus(np.array([w]))[0]
        if assumption == "prony"
        else case.propellant.shear_modulus
    )
    stress = modulus * r0 * dpsi_dr
    return x, twist, stress


def station_values(case, assumption: str):
    """Per-station twist and bond stress of the slice model per unit booster torque at the chug frequency."""
    model = torsion_model(case, assumption, FULL)
    import control

    h = np.asarray(control.frequency_response(model.ss, [2 * np.pi * CHUG_HZ]).complex)[:, 0, 0]
    names = list(model.output_units)
    out = {}
    for a in case.system.attachments:
        out[a.station] = (
            h[names.index(f"propellant_twist_{a.station}")],
            h[names.index(f"propellant_interface_shear_stress_{a.station}")],
        )
    return out


def main() -> None:
    case = load_case("atlas-fire")
    print("## FE against the closed form (uniform Atlas grain, bonded face held)\n")
    fe_convergence(case)
    print("\n## Atlas system frequencies [rad/s], elastic propellant\n")
    slices = undamped_modes(assemble(case.system, "elastic"))[0][1:9]
    cont_system = case.with_coupling_model("continuum").system
    rows = {"slices (fixed-interface, 12 modes each)": slices}
    timings = {}
    for radial in (4, 8, 16):
        for modes in (12, 24, 48):
            start = time.perf_counter()
            model = assemble(cont_system, "elastic", propellant_modes=modes, grain_radial_elements=radial)
            w = undamped_modes(model)[0][1:9]
            timings[(radial, modes)] = time.perf_counter() - start
            rows[f"continuum, {radial} radial elements, {modes} modes ({model.grain.fe.n_dofs} dofs)"] = w
    print("| model | " + " | ".join(f"ω{k}" for k in range(1, 9)) + " |")
    print("|---|" + "---|" * 8)
    for name, w in rows.items():
        print(f"| {name} | " + " | ".join(f"{v:.2f}" for v in w) + " |")
    print("\ntime (mesh, reduction, assembly, modes):", {k: f"{v:.2f} s" for k, v in timings.items()})
    print("\n## Tapered bore (conocyl: 4.5 in aft to 6 in forward), elastic [rad/s]\n")
    c = case.propellant
    tapered = dataclasses.replace(cont_system, bore=BoreProfile((0.0, c.length), (4.5 * IN, 6.0 * IN)))
    w_t = undamped_modes(assemble(tapered, "elastic"))[0][1:9]
    w_u = undamped_modes(assemble(cont_system, "elastic"))[0][1:9]
    print("| bore | J_grain [kg m²] | " + " | ".join(f"ω{k}" for k in range(1, 9)) + " |")
    print("|---|---|" + "---|" * 8)
    for name, system, w in (("uniform 4.5 in", cont_system, w_u), ("4.5 -> 6 in", tapered, w_t)):
        print(
            f"| {name} | {system.grain().polar_inertia():.2f} | " + " | ".join(f"{v:.2f}" for v in w) + " |"
        )
    print("\n## The rigid propellant: the continuum's stiff limit against the slices' lumping [rad/s]\n")
    w_rigid = undamped_modes(assemble(cont_system, "rigid"))[0][1:8]
    w_lumped = undamped_modes(assemble(case.system, "rigid"))[0][1]
    print(f"first mode: continuum rigid {w_rigid[0]:.1f}, slices rigid {w_lumped:.1f}")
    for factor in (1e2, 1e4, 1e6):
        stiff = dataclasses.replace(
            cont_system, propellant=dataclasses.replace(c, shear_modulus=c.shear_modulus * factor)
        )
        w = undamped_modes(assemble(stiff, "elastic"))[0][1:8]
        print(
            f"elastic continuum with G x {factor:g}: first seven within {np.abs(w / w_rigid - 1).max():.2e}"
        )
    print("\n## Twist and bond stress along the grain at the chug frequency, per unit booster torque\n")
    fig, (ax_t, ax_s) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    start = cont_system.grain_start_x()
    for assumption, color in (("elastic", "C0"), ("prony", "C2")):
        x, twist, stress = along_the_grain(case, assumption)
        ax_t.plot((x + start) / IN, np.abs(twist), color=color, label=f"continuum, {assumption}")
        ax_s.plot((x + start) / IN, np.abs(stress), color=color)
        print(
            f"{assumption}: peak |twist| {np.abs(twist).max():.3e} rad/(N m), peak |bond stress| "
            f"{np.abs(stress).max():.3e} Pa/(N m) along the grain"
        )
        for station, (t_s, s_s) in station_values(case, assumption).items():
            xs = case.system.vehicle.stations[case.system.vehicle.index[station]].position
            ax_t.plot(xs / IN, abs(t_s), "o", color=color, mfc="none")
            ax_s.plot(xs / IN, abs(s_s), "o", color=color, mfc="none")
            at = np.clip(xs - start, 0.0, x[-1])  # a station beyond the grain's end: read at the end
            t_c, s_c = np.interp(at, x, np.abs(twist)), np.interp(at, x, np.abs(stress))
            print(
                f"  station {station}: slice twist {abs(t_s):.3e}, stress {abs(s_s):.3e}; continuum/slice "
                f"twist {t_c / abs(t_s):.2f}, stress {s_c / abs(s_s):.2f}"
            )
    ax_t.set_ylabel("|twist| per booster torque [rad/(N m)]")
    ax_t.set_title(
        f"atlas-fire at {CHUG_HZ:g} Hz: continuum grain (lines) and slices (circles, at their stations)"
    )
    ax_t.legend()
    ax_s.set_ylabel("|bond shear stress| [Pa/(N m)]")
    ax_s.set_xlabel("vehicle station x [in]")
    fig.tight_layout()
    fig.savefig(FIGURE, dpi=120)
    print(f"wrote {FIGURE}")


if __name__ == "__main__":
    main()
