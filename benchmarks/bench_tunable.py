"""The tunable-temperature FMU (atlas-fire prony, -40..60 degC): the temperature model's training time, the
native FMU's initialization (temperature set, A formed) and first step (the matrix exponential of that
step), and its per-step cost against a fixed native FMU of the very same reduced model (the same states, in
modal form), both alone in a plain C loop; three repeats, min and median. Then its accuracy: the chug's
peaks from the FMU in fmpy at the model's 20 held-out temperatures against the full model built at each
(examples/tunable_temperature.py's runs).

    .venv/bin/python -m benchmarks.bench_tunable
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from benchmarks.bench_fmu import c_host_cost
from benchmarks.bench_propellant import machine
from fmu_build.builder import build_fmu
from modal_model import load_case
from modal_model.tunable import parametric_model
from response.threads import one_thread
from tests.helpers import Slave

REPEATS = 3
STEPS = 20_000


def _initialization(path: Path) -> float:
    """Seconds of the FMI calls that set the temperature and initialize an instantiated FMU (fmpy)."""
    slave = Slave(path, start=False)
    start = time.perf_counter()
    slave.fmu.setReal([slave.vr["temperature"]], [253.15])
    slave.start()
    seconds = time.perf_counter() - start
    slave.fmu.freeInstance()
    return seconds


def _spread(values: list[float], scale: float, unit: str) -> str:
    return f"min {min(values) * scale:.3g} {unit}, median {statistics.median(values) * scale:.3g} {unit}"


def main() -> None:
    print(machine())
    case = load_case("atlas-fire")
    with one_thread(), tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        start = time.perf_counter()
        model = parametric_model(case, "prony", {"temperature": (233.15, 333.15)})
        print(
            f"temperature model: {model.states} states, {model.errors.max():.2e} at {len(model.held_out)} "
            f"held-out temperatures, trained in {time.perf_counter() - start:.1f} s"
        )
        tunable = build_fmu(model.tunable, folder / "tunable.fmu", backend="native")
        fixed = build_fmu(model.at(case.temperature), folder / "fixed.fmu", backend="native")
        init = [_initialization(tunable) for _ in range(REPEATS)]
        first = [c_host_cost(tunable, folder / f"first{k}", steps=1) for k in range(REPEATS)]
        step = {
            name: [c_host_cost(path, folder / f"{name}{k}", steps=STEPS) for k in range(REPEATS)]
            for name, path in (("tunable", tunable), ("fixed", fixed))
        }
        print(f"initialization (set temperature, initialize; fmpy's calls): {_spread(init, 1e3, 'ms')}")
        print(f"first step (its discretization: expm of {model.states + 2} x {model.states + 2}): "
              f"{_spread(first, 1e3, 'ms')}")  # fmt: skip
        for name, values in step.items():
            print(
                f"per step, {name} native FMU ({model.states} states), C loop: {_spread(values, 1e6, 'us')}"
            )
        ratios = [t / f for t, f in zip(step["tunable"], step["fixed"], strict=True)]
        print(f"tunable / fixed per step: {_spread(ratios, 1, 'x')}")
        print(held_out_peaks(case, model, tunable))


def held_out_peaks(case, model, path: Path) -> str:
    """The FMU's chug peaks at each held-out temperature against the full model's, relative."""
    import runpy

    example = runpy.run_path(str(Path(__file__).parents[1] / "examples" / "tunable_temperature.py"))
    t, torque, step = example["chug_history"](case)
    worst = {name: (0.0, None) for name in example["OUTPUTS"]}
    for temperature in model.held_out[:, 0]:
        ours = example["fmu_peaks"](path, temperature, t, torque, step)
        full = example["full_peaks"](case, temperature, torque, step)
        for name in worst:
            error = abs(ours[name] / full[name] - 1.0)
            if error > worst[name][0]:
                worst[name] = (error, temperature)
    lines = [
        f"chug peaks at {len(model.held_out)} held-out temperatures, FMU in fmpy against the full model:"
    ]
    for name, (error, temperature) in worst.items():
        lines.append(
            f"  {name}: largest relative difference {error:.1e} (at {temperature - 273.15:.1f} degC)"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
