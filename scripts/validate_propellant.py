"""Regenerate the propellant tables of docs/VALIDATION.md (prints Markdown to stdout).

.venv/bin/python scripts/validate_propellant.py
"""

from __future__ import annotations

import numpy as np

from modal_model import BOUNDARIES, asymptotic_shear_modes, load_case, radial_fe_modes, shear_modes
from modal_model.propellant.shear_modes import dimensionless_roots
from modal_model.propellant.viscoelastic import viscoelastic_frequency

CASES = ("atlas-fire", "disc-shaft-neoprene", "disc-shaft-steel")


def rel(a, b):
    mask = b > 0
    return np.abs(a[mask] - b[mask]) / b[mask]


def modes_table():
    print("### Exact shear modes of the built-in cylinders (first 6, ω in rad/s)\n")
    print("| case | boundary | " + " | ".join(f"ω{i}" for i in range(6)) + " |")
    print("|---|---|" + "---|" * 6)
    for name in CASES:
        c = load_case(name).propellant
        for b in BOUNDARIES:
            m = shear_modes(c, 6, b)
            print(f"| {name} | {b} | " + " | ".join(f"{w:.2f}" for w in m.omega) + " |")
    print()


def convergence_table():
    print("### FE convergence: max relative error of λ over the first 9 modes\n")
    print("Uniform mesh for free faces, graded (0.5) mesh for a pinned bore (the library default).\n")
    sizes = (10, 20, 40, 80, 160)
    print("| case | boundary | degree | " + " | ".join(f"{n} el." for n in sizes) + " | observed order |")
    print("|---|---|---|" + "---|" * (len(sizes) + 1))
    for name in CASES:
        c = load_case(name).propellant
        for b in BOUNDARIES:
            exact = shear_modes(c, 9, b)
            for degree in (1, 2, 3):
                errs = [
                    rel(
                        radial_fe_modes(c, 9, b, n_elements=n, degree=degree).eigenvalues, exact.eigenvalues
                    ).max()
                    for n in sizes
                ]
                order = np.log2(errs[1] / errs[2])
                cells = " | ".join(f"{e:.1e}" for e in errs)
                print(f"| {name} | {b} | {degree} | {cells} | {order:.2f} |")
    print()


def grading_table():
    print("### Mesh grading (cubic, 80 elements, 9 modes): max relative error of λ\n")
    print("| Ri/R0 | boundary | uniform | graded 0.5 | logarithmic |")
    print("|---|---|---|---|---|")
    from modal_model import HollowCylinder

    for rho in (0.01, 0.0714, 0.3, 0.9):
        c = HollowCylinder(1.0, rho, 1.0, 1.0, 1.0)
        for b in ("free-free", "pinned-free"):
            exact = shear_modes(c, 9, b)
            errs = [
                rel(
                    radial_fe_modes(c, 9, b, n_elements=80, degree=3, grading=g).eigenvalues,
                    exact.eigenvalues,
                ).max()
                for g in (0.0, 0.5, 1.0)
            ]
            print(f"| {rho} | {b} | " + " | ".join(f"{e:.1e}" for e in errs) + " |")
    print()


def orthogonality_table():
    print("### Orthogonality (eq B-8), 15 modes, 600-point Gauss–Legendre\n")
    print("| case | boundary | max off-diagonal / diagonal | max rel. diff. closed-form vs quadrature mass |")
    print("|---|---|---|---|")
    for name in CASES:
        c = load_case(name).propellant
        for b in BOUNDARIES:
            m = shear_modes(c, 15, b)
            x, w = np.polynomial.legendre.leggauss(600)
            r = c.inner_radius + 0.5 * c.thickness * (x + 1)
            w = 0.5 * c.thickness * w
            p = m.shape(r)
            gram = (p * (w * r)) @ p.T
            d = np.sqrt(np.outer(np.diag(gram), np.diag(gram)))
            off = np.abs(gram / d - np.eye(15)).max()
            qm = 2 * np.pi * c.length * c.density * np.diag(gram)
            print(f"| {name} | {b} | {off:.1e} | {np.abs(qm / m.generalized_mass - 1).max():.1e} |")
    print()


def asymptotic_table():
    print("### Appendix C asymptotic approximation against the exact solution (free-free)\n")
    print("| case | mode | λ exact [1/m] | λ asymptotic | rel. error λ | rel. error I_F |")
    print("|---|---|---|---|---|---|")
    for name in CASES:
        c = load_case(name).propellant
        e, a = shear_modes(c, 7, "free-free"), asymptotic_shear_modes(c, 7)
        for i in (1, 2, 3, 6):
            print(
                f"| {name} | {i} | {e.eigenvalues[i]:.6g} | {a.eigenvalues[i]:.6g} | "
                f"{abs(a.eigenvalues[i] / e.eigenvalues[i] - 1):.1e} | "
                f"{abs(a.generalized_mass[i] / e.generalized_mass[i] - 1):.1e} |"
            )
    print()


def windows_table():
    rho = np.linspace(0.01, 0.99, 2000)
    print("### Root windows over 2,000 ratios Ri/R0 in [0.01, 0.99], 50 roots each\n")
    print(
        "| boundary | min (t_k/π − k) | max (t_k/π − k) | min spacing/π | max spacing/π | λR0 rises with Ri |"
    )
    print("|---|---|---|---|---|---|")
    k = np.arange(1, 51)
    for b in BOUNDARIES:
        t = dimensionless_roots(rho, b, 50)
        d = np.diff(t, axis=1) / np.pi
        lam = t / (1 - rho[:, None])
        print(
            f"| {b} | {(t / np.pi - k).min():.3f} | {(t / np.pi - k).max():.3f} | {d.min():.3f} | "
            f"{d.max():.3f} | {bool((np.diff(lam, axis=0) > 0).all())} |"
        )
    print()


def viscoelastic_table():
    case = load_case("atlas-fire")
    c, v = case.propellant, case.viscoelastic
    m = shear_modes(c, 6)
    wv = viscoelastic_frequency(m.omega, c.shear_modulus, v)
    print("### Atlas FIRE viscoelastic frequencies (eq 2-39, K1 = 2.47 psi·s, κ = 1, ω in rad/s)\n")
    print("| mode | ω_e [rad/s] | ω_v [rad/s] | G1(ω_v)/G0 |")
    print("|---|---|---|---|")
    for i in range(6):
        print(f"| {i} | {m.omega[i]:.2f} | {wv[i]:.2f} | {v.storage(wv[i]) / c.shear_modulus:.2f} |")
    print()


if __name__ == "__main__":
    modes_table()
    windows_table()
    convergence_table()
    grading_table()
    orthogonality_table()
    asymptotic_table()
    viscoelastic_table()
