"""System benchmarks: the full Atlas three-assumption solve at default settings, the FE reference, and the
continuum grain (mesh, reduction, coupled solve; the state-space sizes it gives).

.venv/bin/python benchmarks/bench_system.py
"""

from __future__ import annotations

import time

from benchmarks.bench_propellant import best_of, machine
from modal_model import load_case
from modal_model.coupled.assembly import assemble
from modal_model.coupled.coupling import couple
from modal_model.models import FULL, torsion_model


def main() -> None:
    print(machine())
    start = time.perf_counter()
    case = load_case("atlas-fire")
    print(f"load_case('atlas-fire') (cold, pint registry included): {time.perf_counter() - start:.3f} s")
    system = case.system

    def three():
        return [couple(system, a) for a in ("elastic", "viscoelastic", "rigid")]

    three()
    print(f"Atlas, three assumptions, default settings (warm): {best_of(three, repeat=5) * 1e3:8.1f} ms")
    for a in ("elastic", "viscoelastic", "rigid"):
        print(f"  {a:12s} {best_of(lambda a=a: couple(system, a), repeat=5) * 1e3:8.1f} ms")
    for basis in ("free-free",):
        t = best_of(lambda basis=basis: couple(system, "elastic", basis=basis), repeat=3)
        print(f"  elastic, {basis} (40 modes) {t * 1e3:8.1f} ms")
    t = best_of(lambda: couple(system, "elastic", basis="free-free", method="lagrange"), repeat=3)
    print(f"  elastic, free-free lagrange  {t * 1e3:8.1f} ms")
    for n in (40, 60):
        t = best_of(lambda n=n: couple(system, "elastic", method="fe", fe_elements=n), repeat=3)
        print(f"FE reference, 4 slices x {n} cubic elements: {t * 1e3:8.1f} ms")
    continuum = case.with_coupling_model("continuum")
    start = time.perf_counter()
    couple(continuum.system, "elastic")
    cold = time.perf_counter() - start
    warm = best_of(lambda: couple(continuum.system, "elastic"), repeat=5)
    print(
        f"continuum grain, elastic: {cold * 1e3:8.1f} ms cold (mesh and reduction), {warm * 1e3:8.1f} ms warm"
    )
    for a in ("elastic", "prony"):
        slices, grain = (
            torsion_model(case, a, FULL).ss.nstates,
            torsion_model(continuum, a, FULL).ss.nstates,
        )
        print(f"  state-space states, {a:8s}: slices {slices}, continuum {grain}")
    star = load_case("atlas-fire-star")
    start = time.perf_counter()
    coupled = assemble(star.system, "prony", damping=star.damping)
    cold = time.perf_counter() - start
    fe = coupled.grain.fe
    print(
        f"solid grain, atlas-fire-star (6-point star), prony: {cold:6.2f} s cold (mesh, assembly, reduction, "
        f"coupled model); {fe.n_dofs} FE unknowns ({fe.settings['tetrahedra']} tetrahedra, one of "
        f"{fe.sectors} half-sectors), {coupled.grain.n_modes} grain modes"
    )
    for a in ("elastic", "prony"):
        full, reduced = torsion_model(star, a, FULL).nstates, torsion_model(star, a).nstates
        print(f"  state-space states, {a:8s}: full {full}, reduced {reduced}")


if __name__ == "__main__":
    main()
