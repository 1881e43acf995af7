"""The README's update (atlas-fire prony, four parameters) against the bundled survey: 10 channels x 500
frequencies. Three repeats in this process, min and median of the whole fit, its model builds and the cost
of one build (the case read back, the full modal model, its FRFs at the channels), with the command line's
thread policy (one BLAS thread unless the environment sets one).

    .venv/bin/python -m benchmarks.bench_update
"""

from __future__ import annotations

import runpy
import statistics
import time
from pathlib import Path

from benchmarks.bench_propellant import machine
from response.measured import read_measured
from response.threads import limit_native_threads
from response.updating import update

REPEATS = 3


def main() -> None:
    print(machine())
    limit_native_threads()  # the command line's policy
    example = runpy.run_path(str(Path(__file__).parents[1] / "examples" / "atlas_fire_survey.py"))
    case = example["test_article"]()[0]
    survey = read_measured(example["SURVEY"])
    fits = list(example["GENERATING"])
    seconds, builds = [], 0
    for _ in range(REPEATS):
        start = time.perf_counter()
        result = update(case, "prony", survey, fits)
        seconds.append(time.perf_counter() - start)
        builds = result.evaluations
    shape = f"{len(survey.channels)} channels x {survey.frequency_hz.size} frequencies"
    print(
        f"update, 4 parameters, {shape}: min {min(seconds):.1f} s, "
        f"median {statistics.median(seconds):.1f} s, "
        f"{builds} model builds ({min(seconds) / builds * 1e3:.0f} ms each)"
    )


if __name__ == "__main__":
    main()
