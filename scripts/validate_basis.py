"""Tables of docs/VALIDATION.md section 2b: the fixed-interface basis against the free-free one.

    .venv/bin/python scripts/validate_basis.py

Frequencies against the untruncated FE reference, frequency responses against the exact no-mode reference
(closed-form Bessel dynamic stiffness of every slice), state counts, the viscoelastic column of Table V in
both bases, and the propellant twist of every slice.
"""

from __future__ import annotations

from pathlib import Path

import control
import numpy as np

from modal_model import load_case
from modal_model.coupled.assembly import assemble, undamped_modes
from modal_model.coupled.coupling import couple, fe_reference
from modal_model.coupled.damping import UNDAMPED
from modal_model.models import FULL, ModelOptions, torsion_model
from modal_model.statespace.dynamic_stiffness import exact_response
from modal_model.statespace.reduction import NONE

CHAIN = str(Path(__file__).parents[1] / "tests" / "cases" / "chain.toml")
COUNTS = (2, 3, 5, 10, 20, 40, 80)


def rate(errors: list[float], counts=COUNTS) -> str:
    """Observed order from the last two points above round-off."""
    pairs = [(n, e) for n, e in zip(counts, errors, strict=True) if e > 5e-9]
    if len(pairs) < 2:
        return "-"
    (n0, e0), (n1, e1) = pairs[-2], pairs[-1]
    return f"{np.log(e0 / e1) / np.log(n1 / n0):.1f}"


def frequency_table() -> None:
    print("### Frequency error against the FE reference (first 8 system frequencies, max |relative error|)\n")
    print("| case | basis | " + " | ".join(f"N={n}" for n in COUNTS) + " | observed order |")
    print("|---|---|" + "---|" * (len(COUNTS) + 1))
    for name in ("atlas-fire", "disc-shaft-neoprene"):
        system = load_case(name).system
        reference = fe_reference(system, n_elements=100, degree=3).omega[1:9]
        for label, basis, residual in (
            ("fixed-interface + residual (default)", "fixed-interface", True),
            ("fixed-interface, plain Craig-Bampton", "fixed-interface", False),
            ("free-free (report)", "free-free", True),
        ):
            errors = []
            for n in COUNTS:
                model = assemble(system, "elastic", basis, propellant_modes=n, residual=residual)
                errors.append(float(np.abs(undamped_modes(model)[0][1:9] / reference - 1).max()))
            cells = " | ".join(f"{e:.1e}" for e in errors)
            print(f"| {name} | {label} | {cells} | {rate(errors)} |")
    print()


def _clear(f: np.ndarray, marks: np.ndarray) -> np.ndarray:
    return (
        np.all(np.abs(f[:, None] / marks[None, :] - 1) > 0.01, axis=1)
        if marks.size
        else np.ones(f.size, bool)
    )


def response_table() -> None:
    print(
        "### Frequency-response error against the exact reference (undamped, 1-300 Hz, 600 points more than "
        "1 % from every resonance and anti-resonance; max |relative error|; twist: worst slice)\n"
    )
    counts = (3, 6, 9, 12, 20, 40)
    print("| case | basis | output | " + " | ".join(f"N={n}" for n in counts) + " |")
    print("|---|---|---|" + "---|" * len(counts))
    f = np.geomspace(1.0, 300.0, 600)
    for name in ("atlas-fire", "disc-shaft-neoprene", CHAIN):
        case = load_case(name)
        g0 = case.propellant.shear_modulus
        exact = exact_response(case.system, case.signals, f, lambda w, g0=g0: np.full(w.shape, g0), UNDAMPED)
        resonances = couple(case.system, "elastic", propellant_modes=60).frequency_hz[1:]
        clear = _clear(f, resonances)
        twists = [k for k in exact if k.startswith("propellant_twist_")]
        for basis in ("fixed-interface", "free-free"):
            rows = {"attach_accel": [], "propellant twist": []}
            for n in counts:
                model = torsion_model(
                    case,
                    "elastic",
                    ModelOptions(reduction=NONE, undamped=True, basis=basis, propellant_modes=n),
                )
                h = np.asarray(control.frequency_response(model.ss, 2 * np.pi * f).complex)
                values = {k: h[i, 0] for i, k in enumerate(model.output_units)}
                worst = {}
                for k in ["attach_accel", *twists]:
                    a = np.abs(exact[k])
                    minima = f[np.flatnonzero((a[1:-1] < a[:-2]) & (a[1:-1] < a[2:])) + 1]
                    ok = clear & _clear(f, minima)
                    worst[k] = float(np.max(np.abs(values[k][ok] - exact[k][ok]) / a[ok]))
                rows["attach_accel"].append(worst["attach_accel"])
                rows["propellant twist"].append(max(worst[k] for k in twists))
            for output, errors in rows.items():
                cells = " | ".join(f"{e:.1e}" for e in errors)
                print(f"| {case.name} | {basis} | {output} | {cells} |")
    print()


def sizes_table() -> None:
    print("### Default model sizes (states of the state-space model)\n")
    print("| case | assumption | fixed-interface (default, 12 modes) | free-free (40 modes) |")
    print("|---|---|---|---|")
    for name in ("atlas-fire", "disc-shaft-neoprene", "disc-shaft-steel"):
        case = load_case(name)
        for a in case.assumptions():
            fixed = torsion_model(case, a, ModelOptions(reduction=NONE, basis="fixed-interface")).ss.nstates
            free = torsion_model(case, a, ModelOptions(reduction=NONE, basis="free-free")).ss.nstates
            print(f"| {name} | {a} | {fixed} | {free} |")
    print()


def table_v() -> None:
    print("### Table V, viscoelastic column (eq 2-39) in both bases [rad/s]\n")
    system = load_case("atlas-fire").system
    print("| model | ω1..ω6 |")
    print("|---|---|")
    print("| report | 252, 382, 511, 696, 742, 886 |")
    for basis in ("free-free", "fixed-interface"):
        omega = couple(system, "viscoelastic", basis=basis).omega[1:7]
        print(f"| {basis} | {', '.join(f'{w:.1f}' for w in omega)} |")
    print()


def slice_twists() -> None:
    print("### Propellant twist of every slice per unit booster torque at 40 Hz (damped default models)\n")
    case = load_case("atlas-fire")
    stations = [a.station for a in case.system.attachments]
    print("| assumption | " + " | ".join(f"slice {s} [rad/(N·m)]" for s in stations) + " | largest / first |")
    print("|---|" + "---|" * (len(stations) + 1))
    w = np.array([2 * np.pi * 40.0])
    for a in ("elastic", "viscoelastic"):
        model = torsion_model(case, a, FULL)
        names = list(model.output_units)
        values = [
            abs(
                complex(
                    np.asarray(
                        control.frequency_response(
                            model.ss[names.index(f"propellant_twist_{s}"), 0], w
                        ).complex
                    ).ravel()[0]
                )
            )
            for s in stations
        ]
        cells = " | ".join(f"{v:.3e}" for v in values)
        print(f"| {a} | {cells} | {max(values) / values[0]:.1f} |")
    print()


if __name__ == "__main__":
    frequency_table()
    response_table()
    sizes_table()
    table_v()
    slice_twists()
