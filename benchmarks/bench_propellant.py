"""Propellant benchmarks: first 9 modes of one geometry, and a sweep of 10,000 geometries.

    .venv/bin/python benchmarks/bench_propellant.py

Figures go into docs/VALIDATION.md (Benchmarks) with the machine they were measured on.
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np

from modal_model import HollowCylinder, load_case, radial_fe_modes, shear_modes
from modal_model.propellant.shear_modes import dimensionless_roots


def best_of(fn, repeat: int = 7, number: int = 1) -> float:
    """Best wall time of `repeat` runs of `number` calls, per call [s]."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - start) / number)
    return min(times)


def machine() -> str:
    """One line naming the machine the figures come from."""
    return (
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}"
    )


def main() -> None:
    print(machine())
    atlas = load_case("atlas-fire").propellant
    shear_modes(atlas, 9)  # warm caches (imports, pint)
    t_one = best_of(lambda: shear_modes(atlas, 9), number=20)
    print(f"shear_modes(atlas, 9 modes), exact:           {t_one * 1e3:8.3f} ms per call")
    t_fe = best_of(lambda: radial_fe_modes(atlas, 9, n_elements=80, degree=3), repeat=3)
    print(f"radial_fe_modes(atlas, 9, 80 cubic elements): {t_fe * 1e3:8.3f} ms per call")

    rng = np.random.default_rng(1)
    ratios = rng.uniform(0.01, 0.99, 10_000)
    t_vec = best_of(lambda: dimensionless_roots(ratios, "free-free", 9), repeat=3)
    print(
        f"10,000 geometries x 9 roots, vectorized:     {t_vec:8.3f} s  ({t_vec / 1e4 * 1e6:.1f} us/geometry)"
    )
    sample = ratios[:500]
    t_loop = best_of(
        lambda: [shear_modes(HollowCylinder(1.0, r, 1.0, 1.0, 1.0), 10) for r in sample], repeat=3
    )
    print(f"10,000 geometries, one shear_modes call each (extrapolated from 500): {t_loop * 20:8.3f} s")


if __name__ == "__main__":
    main()
