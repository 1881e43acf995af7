"""Figures. Compute functions return data; these functions only draw it."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display is assumed anywhere

import matplotlib.pyplot as plt
import numpy as np

from modal_model.coupling import SystemModes

from .compare import output_unit


def _save(fig, path: str | Path, dpi: int) -> Path:
    """Lay out, write and close a figure."""
    fig.tight_layout()
    fig.savefig(Path(path), dpi=dpi)
    plt.close(fig)
    return Path(path)


#: One color per propellant assumption in every figure.
COLORS = {"elastic": "tab:red", "viscoelastic": "tab:blue", "prony": "tab:green", "rigid": "tab:gray"}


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
    return _save(fig, path, 120)


def plot_bode(fr, path: str | Path, title: str = "") -> Path:
    """Magnitude and phase of a :class:`response.frequency.FrequencyResponse`, assumptions overlaid.

    Frequency in Hz; each assumption's undamped system frequencies (rad/s) marked on the magnitude axes.
    """
    fig, (ax_m, ax_p) = plt.subplots(
        2, 1, figsize=(9, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]}
    )
    colors = COLORS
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
    return _save(fig, path, 120)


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
    return _save(fig, path, 110)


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
    return _save(fig, path, 110)


def plot_prony(report, path: str | Path) -> Path:
    """Fitted G′ and G″ (and tan δ) against the data or law they were fitted to, log–log."""
    fit = report.material.fit
    g = report.modulus
    f = report.frequency_hz
    fig, (ax, ax_t) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax.loglog(f, g.real, color="tab:blue", label="G′ Prony series")
    ax.loglog(
        f,
        g.imag,
        color="tab:red",
        label="G″ Prony series (implied)" if fit and fit.loss is None else "G″ Prony series",
    )
    if fit is not None:
        targets = (("G′", fit.storage, "tab:blue"), ("G″", fit.loss, "tab:red"))
        for label, values, color in targets:
            if values is not None:
                f_data = fit.frequency_hz / report.shift
                ax.loglog(f_data, values, "o", ms=2.5, color=color, alpha=0.5, label=f"{label} {fit.source}")
    ax.set_ylabel("modulus [Pa]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax_t.semilogx(f, g.imag / g.real, color="k")
    ax_t.set_ylabel("tan δ = G″/G′")
    ax_t.set_xlabel("frequency [Hz]")
    ax_t.grid(True, which="both", alpha=0.3)
    temperature = "" if report.temperature_k is None else f" at {report.temperature_k - 273.15:.1f} °C"
    ax.set_title(f"{report.case.name}: Prony series{temperature} ({report.series.n_terms} terms)")
    return _save(fig, path, 110)


def plot_temperature_sweep(comparison, path: str | Path) -> Path:
    """Peak propellant twist and bond shear stress (worst slices) of the prony model against temperature."""
    ts = comparison.temperatures
    celsius = ts.temperature_k - 273.15
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, (key, label) in zip(
        axes,
        (
            ("propellant_twist", "peak propellant twist [rad]"),
            ("propellant_interface_shear_stress", "peak bond shear stress [Pa]"),
        ),
        strict=True,
    ):
        ax.plot(celsius, ts.peaks[key], "o-", color=COLORS["prony"])
        ax.set_xlabel("propellant temperature [°C]")
        ax.set_ylabel(label + " (worst slice)")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{comparison.case.name}: causal (prony) propellant against launch temperature (WLF shift)")
    return _save(fig, path, 110)


def plot_exceedance(result, outputs: list[str], units: dict[str, str], path: str | Path) -> Path:
    """Exceedance curves of a dispersion study: the fraction of samples whose peak exceeds x, per
    assumption, one panel per output (log scale down to 1/N; the 3-sigma level 0.00135 dashed)."""
    fig, axes = plt.subplots(1, len(outputs), figsize=(4.6 * len(outputs), 3.8), squeeze=False)
    for ax, output in zip(axes[0], outputs, strict=True):
        for assumption in result.study.assumptions:
            values = np.sort(result.values(assumption, output))
            if values.size == 0:
                continue
            exceed = 1.0 - np.arange(values.size) / values.size  # P(X >= x_k), >= 1/N
            ax.step(values, exceed, where="post", color=COLORS.get(assumption), label=assumption)
        ax.axhline(0.00135, color="k", lw=0.6, ls="--")
        ax.annotate(
            "3σ (0.135 %)", (0.02, 0.00135), xycoords=("axes fraction", "data"), va="bottom", fontsize=7
        )
        ax.set_yscale("log")
        ax.set_xlabel(f"peak {output} [{units.get(output, '')}]")
        ax.set_ylabel("fraction of samples exceeding")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{result.study.case_name}: {len(result.samples)} samples, seed {result.study.seed}")
    return _save(fig, path, dpi=110)


def plot_sensitivity(correlations: dict, labels: list[str], path: str | Path) -> Path:
    """Rank correlation of each sampled input with each key output, per assumption.

    `correlations`: output -> assumption -> list of ρ (None: no variation) in the order of `labels`.
    """
    outputs = list(correlations)
    fig, axes = plt.subplots(
        1, len(outputs), figsize=(4.6 * len(outputs), 1.0 + 0.55 * len(labels) * 1.5), squeeze=False
    )
    for ax, output in zip(axes[0], outputs, strict=True):
        by_assumption = correlations[output]
        width = 0.8 / max(len(by_assumption), 1)
        y = np.arange(len(labels))
        for k, (assumption, rho) in enumerate(by_assumption.items()):
            values = [np.nan if r is None else r for r in rho]
            ax.barh(y + k * width, values, height=width, color=COLORS.get(assumption), label=assumption)
        ax.set_yticks(y + 0.4 - width / 2, labels, fontsize=8)
        ax.set_xlim(-1.05, 1.05)
        ax.axvline(0.0, color="k", lw=0.5)
        ax.set_xlabel("Spearman rank correlation")
        ax.set_title(f"peak {output}", fontsize=9)
        ax.legend(fontsize=7)
    return _save(fig, path, dpi=110)
