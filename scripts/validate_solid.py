"""Tables and figures of docs/VALIDATION.md section 11: the grain as a 3-D nearly incompressible solid.

    .venv/bin/python scripts/validate_solid.py [PART ...]

PARTS: accuracy, reference, cubic, circle, locking, calculix, star, points, timings (without one: all but
reference and cubic).

A circular bore against the exact free-pinned Bessel modes (mesh convergence and its order); locking:
Taylor-Hood against displacement elements as ν → ½; CalculiX against ours on the Atlas star at ν = 0.49 on
three meshes with Richardson extrapolation; the Atlas star against the cylinder (solid, continuum,
slices): system frequencies, propellant twist and bond stress at the chug frequency; the number of points
and the fillet against the bond stress; the bond stress over the unrolled face (docs/figures/
solid_bond_stress.png); timings. `accuracy` and `reference` are section 17's: the accuracy setting against
the exact circle and CalculiX's star, and the star against a finer CalculiX reference (about 25 minutes and
14 GB); `cubic` the P3/P2 element on the star against that reference (the reference's 25 minutes and 4).
"""

from __future__ import annotations

import dataclasses
import functools
import sys
import tempfile
import time
from pathlib import Path

import control
import matplotlib

matplotlib.use("Agg")
import numpy as np

sys.path.insert(0, str(Path(__file__).parents[1]))

from modal_model import load_case
from modal_model.coupled.assembly import assemble
from modal_model.grain.bore import Bore, CircularBore, StarBore
from modal_model.grain.continuum import BoreProfile, Grain, closed_form_modes, craig_bampton, fixed_face_modes
from modal_model.grain.solid import SolidGrain, SolidSettings, solid_mesh
from modal_model.grain.solid_accuracy import converged_reduction, torsional_modes
from modal_model.grain.solid_fields import bond_stress
from modal_model.models import FULL, torsion_model
from response.bond_stress import bond_stress_at
from response.report.plots import plot_bond_stress
from response.threads import limit_native_threads
from tests.modal_model.calculix import fixed_interface_frequencies, reference_frequencies, station_stiffness

FIGURE = Path(__file__).parents[1] / "docs" / "figures" / "solid_bond_stress.png"
CHUG_HZ = 40.0
ATLAS = load_case("atlas-fire")
C = ATLAS.propellant
STAR = Bore(StarBore(6, 0.1564, 0.08, 0.01))


def grain(bore: Bore, nu: float = 0.4995) -> SolidGrain:
    return SolidGrain(C.outer_radius, C.length, bore, C.density, C.shear_modulus, nu)


def circle_convergence() -> None:
    exact, _ = closed_form_modes(Grain(C.outer_radius, BoreProfile.uniform(C.inner_radius, C.length),
                                           C.density, C.shear_modulus), 4, 8)  # fmt: skip
    print("\n### Circular bore against the Bessel closed form (first 6 torsional modes)\n")
    print("| radial elements | dofs | max rel. error | observed order |")
    print("|---|---|---|---|")
    last = None
    for radial in (2, 3, 4, 6):
        fe = solid_mesh(grain(Bore(CircularBore(C.inner_radius))), radial_elements=radial, angular_elements=2)
        omega, _ = fixed_face_modes(fe, 6)
        error = np.abs(omega / exact[:6] - 1).max()
        order = "" if last is None else f"{np.log(last[1] / error) / np.log(radial / last[0]):.2f}"
        print(f"| {radial} | {fe.n_dofs} | {error:.2e} | {order} |")
        last = (radial, error)


def locking() -> None:
    print("\n### Locking: the Atlas star, radial 2 × angular 3 elements\n")
    print("| elements | ν | first fixed-interface ω [rad/s] | static stiffness aft-fore [N·m/rad] |")
    print("|---|---|---|---|")
    ends = np.array([0.0, C.length])
    for elements in ("taylor-hood", "p2", "p1"):
        for nu in (0.49, 0.499, 0.4999):
            fe = solid_mesh(grain(STAR, nu), radial_elements=2, angular_elements=3, elements=elements)
            omega, _ = fixed_face_modes(fe, 1)
            k = craig_bampton(fe, ("aft", "fore"), ends, 0).stiffness[1, 1]
            print(f"| {elements} | {nu} | {omega[0]:.3f} | {k:.5g} |")


def calculix() -> None:
    print("\n### CalculiX (C3D10) against ours (Taylor-Hood) on the Atlas star, ν = 0.49\n")
    ends = np.array([0.0, C.length])
    meshes = ((2, 3), (4, 6), (6, 9))
    ours, theirs = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for radial, angular in meshes:
            fe = solid_mesh(grain(STAR, 0.49), radial_elements=radial, angular_elements=angular, breaks=ends)
            t0 = time.perf_counter()
            w, _ = fixed_face_modes(fe, 10)
            k = craig_bampton(fe, ("aft", "fore"), ends, 0).stiffness[1, 1]
            t1 = time.perf_counter()
            folder = Path(tmp) / f"m{radial}"
            folder.mkdir()
            wc, kc = fixed_interface_frequencies(fe, folder, 10, 0.49), station_stiffness(fe, folder, 0.49)
            t2 = time.perf_counter()
            ours.append(np.append(w, k))
            theirs.append(np.append(wc, kc))
            print(f"mesh {radial}×{angular}: {fe.n_dofs} dofs, ours {t1 - t0:.1f} s, ccx {t2 - t1:.1f} s")
    ours, theirs = np.array(ours), np.array(theirs)

    def extrapolated(values):  # Richardson from three meshes refined by 2 and 3/2 (h = 1/2, 1/4, 1/6)
        h = 1.0 / np.array([m[0] for m in meshes])
        out = []
        for column in values.T:
            # v = v0 + a h^p through the three meshes: p from the ratio of the two differences
            ps = np.linspace(0.5, 8, 600)
            ratio = (column[1] - column[2]) / (column[0] - column[1])
            p = ps[np.argmin([abs(ratio - (h[1] ** q - h[2] ** q) / (h[0] ** q - h[1] ** q)) for q in ps])]
            a = (column[0] - column[1]) / (h[0] ** p - h[1] ** p)
            out.append((column[2] - a * h[2] ** p, p))
        return out

    e_ours, e_theirs = extrapolated(ours), extrapolated(theirs)
    print("\n| quantity | ours, finest | ccx, finest | ours extrapolated (order) | ccx extrapolated "
          "(order) | extrapolated rel. difference |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for j in range(11):
        name = f"ω{j + 1} [rad/s]" if j < 10 else "stiffness [N·m/rad]"
        (v1, p1), (v2, p2) = e_ours[j], e_theirs[j]
        print(f"| {name} | {ours[-1, j]:.6g} | {theirs[-1, j]:.6g} | {v1:.6g} ({p1:.1f}) | "
              f"{v2:.6g} ({p2:.1f}) | {abs(v2 / v1 - 1):.1e} |")  # fmt: skip


def _with_solid(case, settings):
    case = case.with_coupling_model("solid")
    coupling = case.sections["coupling"]
    return case.with_section("coupling", dataclasses.replace(coupling, solid=settings))


def star_against_cylinder() -> None:
    print("\n### Atlas: the star against the cylinder (elastic and prony, chug at 40 Hz, 10 kN·m)\n")
    amplitude = ATLAS.chug["amplitude"]
    variants = {
        "slices (cylinder)": ATLAS,
        "continuum (cylinder)": ATLAS.with_coupling_model("continuum"),
        "solid, cylinder": _with_solid(ATLAS, SolidSettings(Bore(CircularBore(C.inner_radius)))),
        "solid, 6-point star": _with_solid(ATLAS, SolidSettings(STAR)),
    }
    print("| grain | law | first 4 system frequencies [Hz] | peak propellant twist at 40 Hz [rad] | "
          "mean bond stress [Pa] | peak bond stress (away from the ends) [Pa] |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    fields = {}
    for name, case in variants.items():
        for law in ("elastic", "prony"):
            model = torsion_model(case, law, FULL)
            poles = np.linalg.eigvals(np.asarray(model.ss.A))
            hz = np.sort(np.abs(poles[poles.imag > 1]))[:4] / (2 * np.pi)
            w = 2 * np.pi * CHUG_HZ
            h = np.asarray(control.frequency_response(model.ss, [w]).complex)[:, 0, 0] * amplitude
            outputs = list(model.output_units)
            twist = max(abs(h[k]) for k, o in enumerate(outputs) if o.startswith("propellant_twist_"))
            mean = max(
                abs(h[k]) for k, o in enumerate(outputs) if o.startswith("propellant_interface_shear_stress_")
            )
            peak = ""
            if name.startswith("solid"):
                answer = bond_stress_at(case, law, CHUG_HZ, amplitude)
                r = answer.record()
                peak = (f"{r['peak_pa']:.4g} at x = {r['peak_x_m']:.2f} m, θ = {r['peak_theta_deg']:.0f}°; "
                        f"mid-length ring peak/mean {r['mid_ring_peak_over_mean']:.3f}")  # fmt: skip
                fields[name, law] = answer
            print(
                f"| {name} | {law} | {', '.join(f'{f:.2f}' for f in hz)} | {twist:.3g} | {mean:.4g} | "
                f"{peak} |"
            )
    _figure(fields)


def _figure(answers) -> None:
    keys = [("solid, cylinder", "prony"), ("solid, 6-point star", "prony")]
    plot_bond_stress([answers[k] for k in keys], FIGURE, titles=[f"{k[0]}, {k[1]}" for k in keys])
    print(f"\nwrote {FIGURE}")


def points_and_fillets() -> None:
    print(
        "\n### Star points and fillet against the bond stress (the grain alone, its bond turned 1 mrad at "
        "40 Hz)\n"
    )
    print("| points | fillet [m] | valley / point radius [m] | peak / mean bond stress (mid-length ring) |")
    print("|---|---|---|---|")
    w = 2 * np.pi * CHUG_HZ
    shapes = ((4, 0.01, 0.07, 0.170), (6, 0.01, 0.08, 0.1564), (6, 0.02, 0.08, 0.1564),
              (6, 0.005, 0.08, 0.1564), (8, 0.008, 0.085, 0.1467))  # fmt: skip
    for points, fillet, valley, tip in shapes:
        g = grain(Bore(StarBore(points, tip, valley, fillet)))
        ends = np.array([0.0, C.length])
        fe = solid_mesh(g, radial_elements=3, angular_elements=6, breaks=ends)
        from scipy.sparse.linalg import spsolve

        dynamic = (fe.stiffness - w**2 * fe.mass).tocsc()
        b = fe.bonded
        i = np.setdiff1d(np.arange(fe.n_dofs), b)
        field = np.zeros(fe.n_dofs)
        field[b] = fe.interface(ends) @ np.array([1e-3, 1e-3])
        field[i] = spsolve(dynamic[i][:, i], -(dynamic[i][:, b] @ field[b]))
        s = bond_stress(fe, field, w)
        ring = np.abs(s.x - 0.5 * C.length) < 0.06
        values = np.abs(s.stress[ring])
        print(f"| {points} | {fillet} | {valley} / {tip} | {values.max() / values.mean():.4f} |")


def timings() -> None:
    case = load_case("atlas-fire-star")
    start = time.perf_counter()
    model = torsion_model(case, "prony", FULL)
    built = time.perf_counter() - start
    red = assemble(case.require_system(), "prony", damping=case.damping).grain
    print(
        f"\natlas-fire-star prony: mesh, assembly, reduction and coupled model {built:.1f} s; "
        f"{red.fe.n_dofs} FE unknowns ({red.fe.settings['tetrahedra']} tetrahedra, half-sector); "
        f"{red.n_modes} grain modes; full state space {model.nstates} states"
    )


def _accuracy_run(grain_: SolidGrain, settings: SolidSettings, stations: np.ndarray, modes: int = 24):
    """The reduction at `settings`' accuracy, its wall time [s] and peak resident memory growth [GB] (in a
    fresh process: ru_maxrss is per process)."""
    import resource

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    red = converged_reduction(grain_, settings, tuple(f"s{k}" for k in range(stations.size)), stations, modes)
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return red, seconds, max(after, before) / 1e6


def _extrapolated(runs: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Richardson over three meshes refined by 1.5 each: the limit, each mode's observed order and the
    extrapolation's own relative size (its error bound)."""
    values = np.array(runs)
    d1, d2 = values[0] - values[1], values[1] - values[2]
    order = np.log(d1 / d2) / np.log(1.5)
    reference = values[2] - d2 / (1.5**order - 1)
    return reference, order, np.abs(d2 / (1.5**order - 1)) / reference


def _calculix_star(star: SolidGrain, meshes, timeout: float = 600.0) -> tuple[np.ndarray, ...]:
    """CalculiX C3D20R on its own graded mesh at each of `meshes`, extrapolated (:func:`_extrapolated`)."""
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, mesh in enumerate(meshes):
            folder = Path(tmp) / f"m{k}"
            folder.mkdir()
            start = time.perf_counter()
            runs.append(
                reference_frequencies(star, mesh, folder, 12, 0.49, timeout, element="C3D20R", grading=2.0)
            )
            print(f"CalculiX C3D20R {mesh}: {time.perf_counter() - start:.1f} s")
    return _extrapolated(runs)


@functools.cache
def _fine_star_reference() -> np.ndarray:
    """The full-length star's torsional frequencies [rad/s] from CalculiX C3D20R on 8-12-18 × 40-60-90
    elements of its own graded mesh, extrapolated (the finest took 12 min and 10.6 GB)."""
    reference, order, spread = _calculix_star(grain(STAR, 0.49), ((8, 8, 40), (12, 12, 60), (18, 18, 90)),
                                              timeout=3600.0)  # fmt: skip
    print("orders", np.round(order[:10], 2), "extrapolation size", np.array2string(spread[:10], precision=1))
    return reference


def fine_reference() -> None:
    """The full-length star against the finer CalculiX reference (:func:`_fine_star_reference`) at
    accuracies 1e-3, 3e-4 and 1e-4, the last with this machine's 200 000-unknown cap lifted (about 10 min
    and 14 GB): the achieved error and the estimate against it."""
    from modal_model.grain import solid

    star = grain(STAR, 0.49)
    stations = ATLAS.require_system().grain_station_x()
    reference = _fine_star_reference()
    print("\n| accuracy | unknowns | time [s], peak [GB] | largest true error | largest estimate | "
          "estimate / true error |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    solid.MAX_DOFS = 400_000  # 1e-4 needs more than the machine's cap: lifted for this check only
    for value in (1e-3, 3e-4, 1e-4):
        red, seconds, memory = _accuracy_run(star, SolidSettings(STAR, 0.49, accuracy=value), stations)
        a = red.accuracy
        error = np.abs(red.omega[a.modes] / reference[: a.modes.size] - 1)
        ratio = a.estimate / error
        print(f"| {value:g} | {red.fe.n_dofs} | {seconds:.0f}, {memory:.1f} | {error.max():.1e} | "
              f"{a.largest:.1e} | {ratio.min():.2f}-{ratio.max():.2f} |")  # fmt: skip


def cubic() -> None:
    """Taylor-Hood P3/P2 on the full-length star against the finer reference: nested pairs of meshes (each
    element of the coarse one cut in two), the stations' nodes in both, for the grading toward the bore and
    the fillets P2/P1 uses and a stronger one: the fine mesh's true error, the order the pair converges at,
    and what a two-mesh estimate assuming order 4 or 5 would make of it (largest true error / largest
    estimate: above 1, the estimate is low)."""
    star = grain(STAR, 0.49)
    stations = ATLAS.require_system().grain_station_x()
    reference = _fine_star_reference()[:10]
    print("\n| grading (radial, angular) | fine mesh | unknowns | time [s] | largest true error (first "
          "nine) | observed order | true / estimate at order 4, 5 |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    pairs = [((2.0, 2.2), (2, 2, 12)), ((2.0, 2.2), (2, 3, 18)), ((2.0, 2.2), (3, 2, 15)),
             ((1.5, 1.6), (3, 2, 15)), ((2.0, 2.2), (3, 3, 13))]  # fmt: skip
    for grading, (r, a, x) in pairs:
        omega = []
        for split in (1, 2):
            start = time.perf_counter()
            counts = {"radial_elements": split * r, "angular_elements": split * a, "axial_elements": x}
            fe = solid_mesh(star, **counts, axial_split=split, breaks=stations, elements="taylor-hood-3",
                            grading=grading)  # fmt: skip
            values, shapes = fixed_face_modes(fe, 24)
            omega.append(values[torsional_modes(fe, shapes)])
            seconds = time.perf_counter() - start
        n = min(omega[0].size, omega[1].size, 10)
        error = np.abs(omega[1][:n] / reference[:n] - 1)
        delta = np.abs(omega[0][:n] / omega[1][:n] - 1)
        observed = np.log2(delta / error + 1)
        ratios = [error.max() / (delta.max() / (2**p - 1)) for p in (4, 5)]
        print(f"| {grading[0]:g}, {grading[1]:g} | {2 * r} × {2 * a} × {x} (× 2) | {fe.n_dofs} | "
              f"{seconds:.1f} | {error.max():.1e} ({error[:9].max():.1e}) | "
              f"{observed.min():.1f}-{observed.max():.1f} | {ratios[0]:.2f}, {ratios[1]:.2f} |")  # fmt: skip


def accuracy() -> None:
    """The accuracy setting: the circular bore against the exact modes, the star against CalculiX on its
    own graded mesh (C3D20R, three meshes at ratio 1.5, Richardson with each mode's observed order), at
    ν = 0.49 for both (CalculiX's displacement elements lock beyond)."""
    stations = ATLAS.require_system().grain_station_x()
    exact, _ = closed_form_modes(Grain(C.outer_radius, BoreProfile.uniform(C.inner_radius, C.length),
                                       C.density, C.shear_modulus), 4, 12)  # fmt: skip
    print("\n### The accuracy setting: circular bore against the exact modes (ν = 0.4995)\n")
    print("| accuracy | mesh (radial × half-sector × axial) | unknowns | time [s] | peak memory [GB] | "
          "largest true error | largest estimate | estimate / true error |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    circle = Bore(CircularBore(C.inner_radius))
    for value in (1e-3, 1e-4):
        red, seconds, memory = _accuracy_run(grain(circle), SolidSettings(circle, accuracy=value), stations)
        a = red.accuracy
        error = np.abs(red.omega[a.modes] / exact[: a.modes.size] - 1)
        m = a.mesh.describe()
        print(f"| {value:g} | {m['radial_elements']} × {m['angular_elements']} × "
              f"{m['axial_elements_before_stations']} | {red.fe.n_dofs} | {seconds:.1f} | {memory:.2f} | "
              f"{error.max():.2e} | {a.largest:.2e} | {(a.estimate / error).min():.2f}-"
              f"{(a.estimate / error).max():.2f} |")  # fmt: skip
    print("\n### The star against CalculiX on its own graded mesh (ν = 0.49)\n")
    star = grain(STAR, 0.49)
    reference, order, spread = _calculix_star(star, ((4, 4, 20), (6, 6, 30), (9, 9, 45)))
    print(
        "\n| mode | CalculiX extrapolated [rad/s] | its order | extrapolation size | "
        + " | ".join(f"ours at {v:g}: error (estimate)" for v in (1e-3, 3e-4))
        + " |"
    )
    print("|---|---|---|---|---|---|")
    ours = []
    for value in (1e-3, 3e-4):
        red, seconds, memory = _accuracy_run(star, SolidSettings(STAR, 0.49, accuracy=value), stations)
        ours.append(red)
        m = red.accuracy.mesh.describe()
        print(f"ours at {value:g}: mesh {m['radial_elements']} × {m['angular_elements']} × "
              f"{m['axial_elements_before_stations']}, {red.fe.n_dofs} unknowns, {seconds:.1f} s, "
              f"{memory:.2f} GB")  # fmt: skip
    for k in range(10):
        cells = []
        for red in ours:
            a = red.accuracy
            cells.append(f"{red.omega[a.modes[k]] / reference[k] - 1:+.1e} ({a.estimate[k]:.1e})")
        print(f"| {k + 1} | {reference[k]:.4f} | {order[k]:.2f} | {spread[k]:.1e} | {' | '.join(cells)} |")


#: Parts run only when named: the finer reference takes about 25 minutes and 14 GB.
LONG = {"reference", "cubic"}
PARTS = {
    "accuracy": accuracy,
    "reference": fine_reference,
    "cubic": cubic,
    "circle": circle_convergence,
    "locking": locking,
    "calculix": calculix,
    "star": star_against_cylinder,
    "points": points_and_fillets,
    "timings": timings,
}

if __name__ == "__main__":
    limit_native_threads()
    for part in sys.argv[1:] or [p for p in PARTS if p not in LONG]:
        PARTS[part]()
