"""Figures. Compute functions return data; these functions only draw it."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display is assumed anywhere

import matplotlib.pyplot as plt
import numpy as np

from modal_model.coupling import SystemModes

from .compare import output_unit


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


def plot_bode(fr, path: str | Path, title: str = "") -> Path:
    """Magnitude and phase of a :class:`response.frequency.FrequencyResponse`, assumptions overlaid.

    Frequency in Hz; each assumption's undamped system frequencies (rad/s) marked on the magnitude axes.
    """
    fig, (ax_m, ax_p) = plt.subplots(
        2, 1, figsize=(9, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]}
    )
    colors = {"elastic": "tab:red", "viscoelastic": "tab:blue", "rigid": "tab:gray"}
    f = fr.frequency_hz
    for name, h in fr.response.items():
        color = colors.get(name)
        ax_m.loglog(f, np.abs(h), color=color, label=name)
        ax_p.semilogx(f, np.degrees(np.unwrap(np.angle(h))), color=color)
        for w in fr.system_omega[name]:
            if f[0] <= w / (2 * np.pi) <= f[-1]:
                ax_m.axvline(w / (2 * np.pi), color=color, lw=0.5, ls=":", alpha=0.8)
    marks = {
        name: ", ".join(f"{w:.0f}" for w in om[(om / (2 * np.pi) >= f[0]) & (om / (2 * np.pi) <= f[-1])][:8])
        for name, om in fr.system_omega.items()
    }
    ax_m.set_ylabel(f"|{fr.output} / {fr.input}|  [{fr.unit}]")
    ax_m.legend(title="propellant", fontsize=8)
    ax_m.grid(True, which="both", alpha=0.3)
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    ax_p.grid(True, which="both", alpha=0.3)
    text = "system frequencies (dotted) [rad/s]:\n" + "\n".join(f"{k}: {v}" for k, v in marks.items())
    ax_m.text(
        0.01,
        0.02,
        text,
        transform=ax_m.transAxes,
        fontsize=7,
        va="bottom",
        bbox={"facecolor": "white", "alpha": 0.8, "lw": 0},
    )
    ax_m.set_title(title or f"{fr.output} per unit {fr.input}")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


COLORS = {"elastic": "tab:red", "viscoelastic": "tab:blue", "rigid": "tab:gray"}


def plot_time_histories(comparison, outputs: list[str], path: str | Path, title: str = "") -> Path:
    """One axes per output, the assumptions overlaid, plus the input torque on top."""
    first = next(iter(comparison.results.values()))
    t = comparison.time
    fig, axes = plt.subplots(
        len(outputs) + 1,
        1,
        figsize=(9, 2.0 + 2.2 * len(outputs)),
        sharex=True,
        gridspec_kw={"height_ratios": [0.6] + [1.0] * len(outputs)},
    )
    axes[0].plot(t, first.history.input / 1e3, color="k", lw=0.8)
    axes[0].set_ylabel(f"{first.history.input_name}\n[kN·m]")
    for ax, output in zip(axes[1:], outputs, strict=True):
        for name, result in comparison.results.items():
            values, suffix = result.series(output)
            ax.plot(t, values, color=COLORS.get(name), lw=0.9, label=name + suffix)
        ax.set_ylabel(f"{output}\n[{output_unit(first.model, output)}]")
        ax.legend(title="propellant", fontsize=7, loc="upper right")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(Path(path), dpi=110)
    plt.close(fig)
    return Path(path)


def plot_sweep(comparison, path: str | Path) -> Path:
    """Peak of the key outputs against chug frequency, per assumption, with the system frequencies marked."""
    sweep = comparison.sweep
    first = next(iter(comparison.results.values()))
    outputs = ["attach_accel", "propellant_interface_torque", "propellant_twist", "twist"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for ax, output in zip(axes.ravel(), outputs, strict=True):
        for name, peaks in sweep.peaks.items():
            ax.plot(sweep.frequency_hz, peaks[output], color=COLORS.get(name), label=name)
            for w in comparison.results[name].system_frequencies_rad_s:
                f = w / (2 * np.pi)
                if sweep.frequency_hz[0] <= f <= sweep.frequency_hz[-1]:
                    ax.axvline(f, color=COLORS.get(name), lw=0.5, ls=":")
        worst = " (worst slice)" if output in sweep.worst_station.get(first.assumption, {}) else ""
        ax.set_title(f"peak |{output}|{worst} [{output_unit(first.model, output)}]", fontsize=10)
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("chug frequency [Hz]")
    axes[0, 0].legend(title="propellant", fontsize=8)
    chug = sweep.chug
    fig.suptitle(
        f"{comparison.case.name}: chug-frequency sweep (amplitude {chug.amplitude:g} N·m, "
        f"{chug.ramp_cycles:g} ramp cycles, hold {chug.hold:g} s, decay {chug.decay:g} s); "
        "dotted: system frequencies",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(Path(path), dpi=110)
    plt.close(fig)
    return Path(path)
