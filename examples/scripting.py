"""How the causal propellant's chug response moves with its temperature: a script in cells.

The `# %%` markers make it a notebook in VS Code, Spyder or Jupytext; run whole, it prints a table and
writes a figure. Every call is lvtorsion's public API (docs/PYTHON.md): a case, its causal (prony) model at
each temperature through the case's WLF shift, the exact zero-order-hold transient against the booster
chug, and the elastic and rigid propellants as the bounds the report compares. A cold propellant is glassy
(stiff): its answer tends to the rigid one's; a warm one is soft and lossy.

    .venv/bin/python examples/scripting.py [--out FOLDER]
"""

# %% The case, the chug and the temperatures
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from modal_model import ModelOptions, load_case, torsion_model
from response import Chug, transient_response

case = load_case("atlas-fire")
chug = Chug(**{k: v for k, v in case.chug.items() if k not in ("duration", "step")})
temperatures_c = np.arange(-40.0, 61.0, 20.0)  # within the case's WLF data
EXACT = ModelOptions(reduction="none")  # the full model: no reduction error in a comparison across T
OUTPUTS = {"bond shear stress [Pa]": "propellant_interface_shear_stress", "attachment acceleration [rad/s²]":
           "attach_accel"}  # fmt: skip


def peaks(model) -> dict[str, float]:
    """Each quantity's peak over the run; a per-slice one's over its slices (the worst slice)."""
    history = transient_response(model, chug, duration="1.2 s", step="0.5 ms")
    return {
        label: max(np.abs(v).max() for k, v in history.outputs.items() if k == key or k.startswith(key + "_"))
        for label, key in OUTPUTS.items()
    }


# %% The causal law at each temperature, the bounds at the case's
causal = [peaks(torsion_model(case.with_temperature(f"{t} degC"), "prony", EXACT)) for t in temperatures_c]
bounds = {law: peaks(torsion_model(case, law, EXACT)) for law in ("elastic", "rigid")}


# %% The table and the figure
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"))
    out = parser.parse_known_args()[0].out  # known only: a notebook kernel passes its own arguments
    out.mkdir(parents=True, exist_ok=True)
    labels = list(OUTPUTS)
    print(f"{case.title}: {chug.text()}")
    print(f"{'T [degC]':>9} " + " ".join(f"{label:>34}" for label in labels))
    for t, row in zip(temperatures_c, causal, strict=True):
        print(f"{t:9.0f} " + " ".join(f"{row[label]:34.5g}" for label in labels))
    for law, row in bounds.items():
        print(f"{law:>9} " + " ".join(f"{row[label]:34.5g}" for label in labels))
    fig, axes = plt.subplots(1, len(labels), figsize=(11, 4), layout="constrained")
    for ax, label in zip(axes, labels, strict=True):
        ax.plot(temperatures_c, [row[label] for row in causal], "o-", label="prony (causal)")
        for law, style in (("elastic", "--"), ("rigid", ":")):
            ax.axhline(bounds[law][label], ls=style, color="k", label=law)
        ax.set(xlabel="propellant temperature [°C]", ylabel=f"peak {label}")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"{case.title}: the chug response against the propellant's temperature")
    fig.savefig(out / "scripting.png", dpi=120)
    print(f"wrote {out / 'scripting.png'}")


if __name__ == "__main__":
    main()
