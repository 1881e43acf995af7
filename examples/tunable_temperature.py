"""One FMU for every launch temperature: atlas-fire's Prony propellant with temperature as an FMI parameter
(-40..60 degC), run in fmpy against the case's chug at three temperatures, each against the full model
built at that temperature from the case. Prints the README's "tunable-run" table.

    .venv/bin/python examples/tunable_temperature.py [--backend native|pythonfmu]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import fmpy
import numpy as np

from fmu_build.builder import build_fmu
from modal_model import load_case
from modal_model.models import full_torsion_model
from modal_model.tunable import parametric_model
from response.signals import Chug

RANGE_K = (233.15, 333.15)
TEMPERATURES_C = (-40.0, 25.0, 60.0)
OUTPUTS = ("attach_accel", "propellant_interface_torque")


def chug_history(case) -> tuple[np.ndarray, np.ndarray, float]:
    """Times [s], the case's chug torque [N·m] on them, the step [s]."""
    run = dict(case.chug)
    duration, step = run.pop("duration"), run.pop("step")
    t = np.arange(0.0, duration + 0.5 * step, step)
    return t, Chug(**run).torque(t), step


def full_peaks(case, temperature_k: float, torque: np.ndarray, step: float) -> dict[str, float]:
    """Peak |y| of the full (unreduced) model built at `temperature_k`, stepped exactly."""
    full = full_torsion_model(case.with_temperature(temperature_k), "prony")
    y = full.stepper().simulate(torque, step)
    names = list(full.output_units)
    return {n: float(np.abs(y[:, names.index(n)]).max()) for n in OUTPUTS}


def fmu_peaks(path: Path, temperature_k: float, t: np.ndarray, torque: np.ndarray, step: float) -> dict:
    """Peak |y| of the FMU run by fmpy (co-simulation) with its temperature parameter set."""
    signal = np.zeros(t.size, dtype=[("time", float), ("booster_torque", float)])
    signal["time"], signal["booster_torque"] = t, torque
    result = fmpy.simulate_fmu(
        str(path),
        start_values={"temperature": temperature_k},
        input=signal,
        stop_time=t[-1],
        output_interval=step,
        output=list(OUTPUTS),
    )
    return {n: float(np.abs(result[n]).max()) for n in OUTPUTS}


def table(backend: str = "native") -> str:
    case = load_case("atlas-fire")
    model = parametric_model(case, "prony", {"temperature": RANGE_K})
    t, torque, step = chug_history(case)
    rows = [
        f"One {backend} FMU, {model.states} states, temperature a parameter from -40 to 60 degC (trained at "
        f"{len(model.training)} temperatures; within {model.errors.max():.1e} of each output's peak at "
        f"{len(model.held_out)} held-out ones), run in fmpy against the chug; `full` is the unreduced model "
        "built at that temperature:",
        "",
        "| temperature [degC] | attach_accel peak [rad/s²] | full "
        "| propellant_interface_torque peak [N·m] | full |",
        "|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        path = build_fmu(model.tunable, Path(tmp) / "tunable.fmu", backend=backend)
        for celsius in TEMPERATURES_C:
            kelvin = celsius + 273.15
            ours, full = fmu_peaks(path, kelvin, t, torque, step), full_peaks(case, kelvin, torque, step)
            cells = [f"{ours[n]:.6g} | {full[n]:.6g}" for n in OUTPUTS]
            rows.append(f"| {celsius:g} | {' | '.join(cells)} |")
    return "\n".join(rows)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", choices=("native", "pythonfmu"), default="native")
    print(table(parser.parse_args().backend))
