"""Dispersion benchmark: per-sample cost and samples per second of an atlas-fire study (four assumptions),
in this process (synchronous) and on the embedded Dask LocalCluster (one worker per core), and with only
the chug varied (the models are reused between samples).

    .venv/bin/python -m benchmarks.bench_dispersion
"""

from __future__ import annotations

import os

from benchmarks.bench_propellant import machine
from modal_model import load_case
from modal_model.models import FULL, statespace
from response.dispersion import make_study, run_study

SAMPLES = 24
PROPELLANT = [
    "propellant.shear_modulus=uniform(150 psi, 250 psi)",
    "propellant.temperature=normal(25 degC, 10 K)",
    "damping.vehicle_ratio=uniform(0.01, 0.03)",
    "chug.frequency=normal(40 Hz, 2 Hz)",
]
CHUG_ONLY = ["chug.frequency=normal(40 Hz, 2 Hz)", "chug.amplitude=uniform(5 kN*m, 15 kN*m)"]


def sample_breakdown(case) -> str:
    """What one atlas-fire sample spends its time on: the case from its document, each assumption's model,
    its stepper (the eigendecomposition) and its chug transient."""
    import time

    import numpy as np

    from modal_model.case import case_from_document
    from modal_model.zoh import ZohStepper
    from response.signals import Chug

    start = time.perf_counter()
    rebuilt = case_from_document(case.name, case.source, case.document)
    parts = [f"case {time.perf_counter() - start:.2f} s"]
    t = np.arange(0.0, 2.0 + 2.5e-4, 5e-4)
    torque = Chug().torque(t)
    for assumption in rebuilt.assumptions():
        t0 = time.perf_counter()
        model = statespace(rebuilt, assumption, FULL)
        t1 = time.perf_counter()
        stepper = ZohStepper(
            *(np.asarray(x, dtype=float) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D))
        )
        t2 = time.perf_counter()
        stepper.simulate(torque, 5e-4)
        t3 = time.perf_counter()
        parts.append(f"{assumption}: model {t1 - t0:.2f} + stepper {t2 - t1:.2f} + transient {t3 - t2:.2f} s")
    return "; ".join(parts)


def main() -> None:
    print(machine())
    case = load_case("atlas-fire")
    print(f"one sample (4000-step transients): {sample_breakdown(case)}")
    for label, vary in (("propellant, damping and chug varied", PROPELLANT), ("chug only", CHUG_ONLY)):
        study = make_study(case, vary, samples=SAMPLES, seed=1)
        for engine in ("synchronous", "local"):
            result = run_study(study, engine)
            per_sample = sum(s.seconds for s in result.samples) / len(result.samples)
            print(
                f"{label:38s} {engine:12s} ({result.workers} x): {result.seconds:6.1f} s for {SAMPLES} "
                f"samples, {SAMPLES / result.seconds:5.2f} samples/s, {per_sample:5.2f} s of work per sample"
            )
    print(f"(cores: {os.cpu_count()}; the local cluster's time includes starting its worker processes)")


if __name__ == "__main__":
    main()
