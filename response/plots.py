"""Figures. Compute functions return data; these functions only draw it."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display is assumed anywhere

import matplotlib.pyplot as plt
import numpy as np

from modal_model.coupling import SystemModes


def plot_system_modes(modes: SystemModes, path: str | Path, count: int = 6, title: str = "") -> Path:
    """System mode shapes like the report's figs. 19–24: vehicle rotation along the stations (eq 3-56,
    springs drawn as lines, so branches show) and propellant rotation φ = ρ/r across the radius (eq 3-55)
    for each slice. Each mode is scaled to a largest rotation of 1.
    """
    system = modes.system
    vehicle = system.vehicle
    elastic = np.flatnonzero(~modes.rigid)[:count]
    r = np.linspace(system.propellant.inner_radius, system.propellant.outer_radius, 80)
    x = vehicle.positions
    index = vehicle.index
    fig, axes = plt.subplots(
        len(elastic),
        2,
        figsize=(10, 2.1 * len(elastic) + 0.8),
        squeeze=False,
        gridspec_kw={"width_ratios": [2.2, 1]},
    )
    for row, k in enumerate(elastic):
        theta = modes.vehicle_shapes[k]
        phi = [modes.propellant_deflection(r, s)[k] / r for s in range(len(system.attachments))]
        scale = max(np.abs(theta).max(), *(np.abs(p).max() for p in phi))
        ax_v, ax_p = axes[row]
        for spring in vehicle.springs:
            i, j = index[spring.a], index[spring.b]
            ax_v.plot(x[[i, j]], theta[[i, j]] / scale, color="tab:blue", lw=1.0)
        ax_v.plot(x, theta / scale, "o", ms=2.5, color="tab:blue")
        for a in system.attachments:
            ax_v.axvline(x[index[a.station]], color="tab:orange", lw=0.6, alpha=0.6)
        ax_v.axhline(0.0, color="k", lw=0.4)
        ax_v.set_ylabel(f"mode {k}\n{modes.omega[k]:.1f} rad/s")
        for s, p in enumerate(phi):
            ax_p.plot(r, p / scale, label=f"slice at {system.attachments[s].station}")
        ax_p.axhline(0.0, color="k", lw=0.4)
    axes[-1, 0].set_xlabel("vehicle station x [m]  (orange: propellant attachments)")
    axes[-1, 1].set_xlabel("propellant radius r [m]")
    axes[0, 0].set_title("vehicle rotation θ (normalized)")
    axes[0, 1].set_title("propellant rotation ρ/r")
    if len(system.attachments) > 1:
        axes[0, 1].legend(fontsize=7)
    fig.suptitle(title or f"System modes, {modes.assumption} propellant ({modes.method})")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
