"""`make demo`'s command timed with lvtorsion's one-thread policy and with the libraries' default threads
(a thread variable set to the core count, which the policy respects), twice each, in fresh processes.

    .venv/bin/python -m benchmarks.bench_demo
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

from benchmarks.bench_propellant import machine

COMMAND = ["-m", "response.cli", "compare", "atlas-fire", "--verify", "--force", "--out"]


def run(env: dict, out: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, *COMMAND, out], env=env, check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    print(machine())
    clean = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    cores = str(os.cpu_count() or 1)
    variants = {
        "one thread (lvtorsion's policy)": clean,
        f"{cores} threads (OPENBLAS_NUM_THREADS={cores}, OMP_NUM_THREADS={cores})": clean
        | {"OPENBLAS_NUM_THREADS": cores, "OMP_NUM_THREADS": cores},
    }
    with tempfile.TemporaryDirectory() as tmp:
        for label, env in variants.items():
            times = [run(env, f"{tmp}/demo") for _ in range(2)]
            runs = ", ".join(f"{t:.1f}" for t in times)
            print(f"make demo's command, {label}: min {min(times):.1f} s, runs {runs}")


if __name__ == "__main__":
    main()
