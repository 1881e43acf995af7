"""Run the atlas-fire torsion FMU with fmpy, as a system-simulation host would, and look at the chug response.

Builds the native FMU of the causal (prony) propellant, steps it through the booster chug with fmpy's FMI 2.0
co-simulation API at a coarse 5 ms master step, once with the input held over each step (zero-order hold) and
once with first-order-hold input derivatives, and compares both with the exact answer (the same FMU at 0.5
ms). Prints the peak bond shear stress of the worst slice and writes a figure.

    .venv/bin/python examples/transient_fmpy.py [--out FOLDER]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from fmu_build.builder import build_fmu
from modal_model import load_case
from modal_model.models import torsion_model
from response.signals import Chug

OUTPUT = "propellant_interface_shear_stress_36"  # the bond of the slice at station 36


def run(path: Path, step: float, duration: float, chug: Chug, hold: str) -> tuple[np.ndarray, np.ndarray]:
    """Step the FMU with fmpy; `hold` is "zero" (values only) or "first" (values and their derivatives)."""
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(path)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="example",
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    times = np.arange(0.0, duration + 0.5 * step, step)
    values = [fmu.getReal([vr[OUTPUT]])[0]]
    for t in times[:-1]:
        fmu.setReal([vr["booster_torque"]], [float(chug.torque(np.array([t]))[0])])
        if hold == "first":  # the torque's slope over the coming step, from the signal itself
            slope = (chug.torque(np.array([t + step]))[0] - chug.torque(np.array([t]))[0]) / step
            fmu.setRealInputDerivatives([vr["booster_torque"]], [1], [float(slope)])
        fmu.doStep(t, step)
        values.append(fmu.getReal([vr[OUTPUT]])[0])
    fmu.terminate()
    fmu.freeInstance()
    return times, np.array(values)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="folder for the figure")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    case = load_case("atlas-fire")
    model = torsion_model(case, "prony")
    path = build_fmu(model, args.out / "atlas_fire_prony.fmu",
                     backend="native")  # fmt: skip
    chug, duration = Chug(frequency=40.0, amplitude=1.0e4), 1.0
    t_ref, reference = run(path, 5e-4, duration, chug, "zero")
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t_ref, reference / 1e3, color="k", lw=1.0, label="exact (0.5 ms steps)")
    for hold, color in (("zero", "tab:red"), ("first", "tab:blue")):
        t, y = run(path, 5e-3, duration, chug, hold)
        exact = np.interp(t, t_ref, reference)
        error = np.abs(y - exact).max() / np.abs(reference).max()
        print(f"{hold + '-order':12s} hold, 5 ms steps: peak {np.abs(y).max() / 1e3:6.3f} kPa, "
              f"largest error {100 * error:5.2f} % of the peak")  # fmt: skip
        ax.plot(t, y / 1e3, "o", ms=2.5, color=color, label=f"{hold}-order hold, 5 ms")
    print(f"exact peak {np.abs(reference).max() / 1e3:.3f} kPa ({OUTPUT})")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{OUTPUT} [kPa]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "transient_fmpy.png", dpi=110)
    print(f"wrote {args.out / 'transient_fmpy.png'}")


if __name__ == "__main__":
    main()
