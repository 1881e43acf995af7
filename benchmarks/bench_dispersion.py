"""Dispersion benchmark: samples per second of the README study (five varied fields, four assumptions) per
route and engine, the study's measured reduced-route error, and where one sample's time goes.

    .venv/bin/python -m benchmarks.bench_dispersion [SAMPLES]

The local cluster's time includes starting its worker processes (about 3 s); its steady rate is measured
over the batches after the first one finished.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from benchmarks.bench_propellant import machine
from modal_model import load_case
from response.study.dispersion import make_study, run_study
from response.threads import one_thread

README_STUDY = [
    "propellant.shear_modulus=uniform(150 psi, 250 psi)",
    "propellant.temperature=normal(25 degC, 10 K)",
    "damping.vehicle_ratio=uniform(0.01, 0.03)",
    "chug.frequency=normal(40 Hz, 2 Hz)",
    "vehicle.stiffness_scale=lognormal(1, 1.05)",
]


def _fastest(work, repeats: int = 3) -> tuple[float, object]:
    """The least of `repeats` wall times [ms] of ``work()`` (warm: the first call pays for allocations) and
    its result."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = work()
        times.append(time.perf_counter() - start)
    return 1e3 * min(times), result


def sample_breakdown(case) -> str:
    """One sample's cost per assumption (least of 3): the full model, each route's set-up and transient."""
    from modal_model.models import FULL, torsion_model
    from modal_model.statespace.projection import interpolation_points, krylov_reduce
    from response.lifted import LiftedTransient
    from response.signals import Chug
    from response.transient import modal_transient

    torque = Chug().torque(np.arange(0.0, 2.0 + 2.5e-4, 5e-4))
    parts = []
    with one_thread():
        for assumption in case.assumptions():
            t_model, full = _fastest(lambda a=assumption: torsion_model(case, a, FULL))
            t_eig, exact = _fastest(lambda m=full: modal_transient(m))
            t_run, _ = _fastest(lambda e=exact: e.simulate(torque, 5e-4))
            points = interpolation_points(full)
            t_krylov, reduced = _fastest(lambda m=full, p=points: krylov_reduce(m, p))
            arrays = [np.asarray(x) for x in (reduced.ss.A, reduced.ss.B, reduced.ss.C, reduced.ss.D)]
            t_run_r, _ = _fastest(lambda a=arrays: LiftedTransient(*a).simulate(torque, 5e-4))
            parts.append(
                f"{assumption} ({full.nstates} states): model {t_model:.1f} ms; exact: eig {t_eig:.1f} ms + "
                f"transient {t_run:.1f} ms; reduced: Krylov to {reduced.nstates} states ({points.size} "
                f"points) {t_krylov:.1f} ms + lifted transient {t_run_r:.1f} ms (its matrices included)"
            )
    return "\n  ".join(parts)


def main() -> None:
    samples = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    print(machine())
    case = load_case("atlas-fire")
    print(f"one sample of each assumption (4000-step chug transient):\n  {sample_breakdown(case)}")
    print(f"README study, {samples} samples (five fields, four assumptions):")
    for route in ("reduced", "exact"):
        n = samples if route == "reduced" else max(8, samples // 5)
        study = make_study(case, README_STUDY, samples=n, seed=1, route=route)
        for engine in ("synchronous", "local"):
            stamps: list[float] = []
            result = run_study(
                study, engine, on_done=lambda count, saved, stamps=stamps: stamps.append(time.perf_counter())
            )
            start = time.perf_counter() - result.seconds
            steady = ""
            if len(stamps) > 2:
                done_after_first = n - len(result.samples) // len(stamps)
                steady = f", steady {done_after_first / (stamps[-1] - stamps[0]):5.1f}/s"
            check = result.check()
            error = f", measured error {check.worst[0]:.1e}" if check is not None and check.worst else ""
            print(
                f"  {route:8s} {engine:12s} ({result.workers} x): {n:5d} samples in {result.seconds:6.1f} s, "
                f"{n / result.seconds:5.1f}/s{steady}{error} (first batch after {stamps[0] - start:.1f} s)"
            )
    print(f"(cores: {os.cpu_count()}; one native thread per sample on every engine)")


if __name__ == "__main__":
    main()
