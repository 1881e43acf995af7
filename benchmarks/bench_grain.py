"""Solid-grain benchmark (issue 34): the mesh, reduction and two-mesh error estimate per accuracy setting
(wall time and peak memory, each run in a fresh process), and a dispersion study's samples per second on the
solid grain (modulus and density varied: one mesh, rescaled) against the slices'.

    .venv/bin/python -m benchmarks.bench_grain

(Model Exchange seconds per simulated second per law: ``benchmarks.bench_reduction``.)
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.bench_propellant import machine

#: One accuracy run in a fresh process: prints {"seconds", "gigabytes", "dofs", "largest_estimate"}.
RUN = """
import json, resource, sys, time
from modal_model import load_case
from modal_model.coupled.grain_coupling import grain_reduction
from response.threads import limit_native_threads
limit_native_threads()
case = load_case(sys.argv[1]).with_coupling_model("solid").with_grain_accuracy(float(sys.argv[2]))
start = time.perf_counter()
red = grain_reduction(case.system, 24)
print(json.dumps({"seconds": time.perf_counter() - start, "dofs": red.fe.n_dofs,
                  "gigabytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6,
                  "largest_estimate": red.accuracy.largest}))
"""
#: (case, accuracy): the star at 1e-4 on cubic elements (about 2 min a run); against references in
#: scripts/validate_solid.py.
SETTINGS = (("atlas-fire", 1e-3), ("atlas-fire", 1e-4), ("atlas-fire-star", 1e-3), ("atlas-fire-star", 1e-4))
REPEAT = 2
#: Samples after the first 8 for the warm rate: enough that they, not the start-up's noise, set the time.
SAMPLES = 400


def accuracy_runs() -> None:
    print(
        "| case (bore) | accuracy | unknowns | time [s], min / median | peak memory [GB] | largest estimate |"
    )
    print("|---|---|---|---|---|---|")
    for case, accuracy in SETTINGS:
        runs = []
        for _ in range(REPEAT):
            done = subprocess.run(
                [sys.executable, "-c", RUN, case, str(accuracy)], capture_output=True, text=True, check=True
            )
            runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
        seconds = [r["seconds"] for r in runs]
        timing = f"{min(seconds):.1f} / {statistics.median(seconds):.1f}"
        print(
            f"| {case} | {accuracy:g} | {runs[0]['dofs']} | {timing} | "
            f"{max(r['gigabytes'] for r in runs):.2f} | {runs[0]['largest_estimate']:.2e} |"
        )


def dispersion_seconds(case: str, samples: int) -> float:
    """Wall seconds of `lvtorsion dispersion` (elastic law, synchronous, G and density varied)."""
    with tempfile.TemporaryDirectory() as tmp:
        argv = [
            str(Path(sys.executable).parent / "lvtorsion"),
            "dispersion",
            case,
            "--samples",
            str(samples),
            "--seed",
            "1",
            "--assumption",
            "elastic",
            "--scheduler",
            "synchronous",
            "--out",
            str(Path(tmp) / "d"),
            "--vary",
            "propellant.shear_modulus=uniform(150 psi, 250 psi)",
            "--vary",
            "propellant.density=normal(0.0635 lb/in^3, 0.001 lb/in^3)",
        ]
        start = time.perf_counter()
        subprocess.run(argv, capture_output=True, text=True, check=True)
        return time.perf_counter() - start


def main() -> None:
    print(machine())
    accuracy_runs()
    print(f"\ndispersion varying G and density (elastic, synchronous; best of {REPEAT}): samples per second")
    print(f"| grain | with the first build (8 samples) | warm (the next {SAMPLES}) |")
    print("|---|---|---|")
    for label, case in (("slices", "atlas-fire"), ("solid star", "atlas-fire-star")):
        few = min(dispersion_seconds(case, 8) for _ in range(REPEAT))
        more = min(dispersion_seconds(case, 8 + SAMPLES) for _ in range(REPEAT))
        print(f"| {label} | {8 / few:.2f} | {SAMPLES / (more - few):.2f} |")


if __name__ == "__main__":
    main()
