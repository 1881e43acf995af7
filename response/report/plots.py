"""Figures. Compute functions return data; these functions only draw it.

One style everywhere: a color per propellant law (the law registry's), units written as rad/s², N·m, axis
ticks in plain numbers (20, not 2×10¹), frequencies in Hz on Hz axes.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display is assumed anywhere

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FuncFormatter, LogLocator

from modal_model.coupled.coupling import SystemModes
from modal_model.errors import require
from modal_model.propellant.laws import color
from modal_model.statespace.outputs import label_of, unit_of

from ..frequency import FrequencyResponse

#: What matplotlib writes: the figure options accept these endings.
FIGURE_FORMATS = ("png", "pdf", "svg")


def _require_comparison(value: object) -> None:
    """InputError unless `value` is run_comparison's result (imported here: the comparison's FMU and
    python-control imports would otherwise load with every figure a command draws)."""
    from ..compare import Comparison

    require(value, Comparison, "comparison", "run_comparison's result")


def _save(fig, path: str | Path, dpi: int) -> Path:
    """Lay out, write and close a figure (the format from the file's ending, checked by the caller)."""
    fig.tight_layout()
    fig.savefig(Path(path), dpi=dpi, format=Path(path).suffix.lstrip(".").lower() or "png")
    plt.close(fig)
    return Path(path)


def _plain(value: float, _=None) -> str:
    """A tick label as a plain number: 20, 0.5, 1e+05 only where plain would be unreadable."""
    if value == 0:
        return "0"
    magnitude = abs(value)
    if 1e-3 <= magnitude < 1e5:
        return f"{value:.6g}"
    return f"{value:.0e}"


def _plain_log_axis(axis) -> None:
    """Major ticks at 1, 2, 5 per decade, labelled as plain numbers."""
    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(_plain))
    axis.set_minor_formatter(FuncFormatter(lambda v, _: ""))


def _title(text: str, width: int = 90) -> str:
    return "\n".join(textwrap.wrap(text, width))


def _branches(vehicle) -> list[list[int]]:
    """The spring tree's chains between junctions and ends (degree ≠ 2), as station index paths: each is
    drawn as its own line, so a branch running beside another at the same x is not one zigzag."""
    index = vehicle.index
    neighbours: dict[int, list[int]] = {i: [] for i in range(len(vehicle.stations))}
    for s in vehicle.springs:
        i, j = index[s.a], index[s.b]
        neighbours[i].append(j)
        neighbours[j].append(i)
    nodes = {i for i, n in neighbours.items() if len(n) != 2} or {0}
    seen, chains = set(), []
    for start in sorted(nodes):
        for nxt in neighbours[start]:
            if (start, nxt) in seen:
                continue
            chain, previous, current = [start], start, nxt
            while True:
                seen |= {(previous, current), (current, previous)}
                chain.append(current)
                if current in nodes or len(neighbours[current]) != 2:
                    break
                previous, current = current, next(n for n in neighbours[current] if n != previous)
            chains.append(chain)
    return chains


def plot_system_modes(modes: SystemModes, path: str | Path, count: int = 6, title: str = "") -> Path:
    """System mode shapes like the report's figs. 19–24: vehicle rotation along the stations (eq 3-56), each
    branch of the spring tree its own labelled line, and the propellant's rotation φ = ρ/r across the radius
    (eq 3-55) at each bonded station. Each mode is scaled to a largest rotation of 1; damped modes (a law
    with its own loss) are shown at the phase of their largest vehicle rotation, with ω_n and ζ.

    Parameters
    ----------
    modes : SystemModes
        ``mode_shapes(system_answer(...))`` of :mod:`response.report.system_report`.
    path : str or Path
    count : int
        The lowest modes drawn.
    title : str

    Returns
    -------
    Path
    """
    require(modes, SystemModes, "modes", "mode_shapes' result")
    system = modes.system
    vehicle = system.vehicle
    elastic = np.flatnonzero(~modes.rigid)[:count]
    x = vehicle.positions
    chains = _branches(vehicle)
    palette = plt.get_cmap("tab10")
    fig, axes = plt.subplots(
        len(elastic),
        2,
        figsize=(11, 2.2 * len(elastic) + 1.0),
        squeeze=False,
        gridspec_kw={"width_ratios": [2.2, 1]},
    )
    grain = system.coupling_model != "slices"
    for row, k in enumerate(elastic):
        theta = modes.vehicle_shapes[k]
        curves = []
        for s in range(len(system.attachments)):
            cylinder = system.slices[s] if not grain else system.propellant
            r = np.linspace(cylinder.inner_radius, cylinder.outer_radius, 60)
            curves.append((r, modes.propellant_deflection(r, s)[k] / r))
        scale = max(np.abs(theta).max(), *(np.abs(c).max() for _, c in curves))
        ax_v, ax_p = axes[row]
        for c, chain in enumerate(chains):
            first, last = vehicle.stations[chain[0]].name, vehicle.stations[chain[-1]].name
            ax_v.plot(
                x[chain],
                theta[chain] / scale,
                "o-",
                ms=2.5,
                lw=1.0,
                color=palette(c % 10),
                label=f"stations {first}–{last}",
            )
        for a in system.attachments:
            ax_v.axvline(x[vehicle.index[a.station]], color="tab:orange", lw=0.6, alpha=0.6)
        ax_v.axhline(0.0, color="k", lw=0.4)
        zeta = "" if modes.damping_ratio is None else f", ζ {modes.damping_ratio[k]:.3f}"
        ax_v.set_ylabel(f"mode {k}\n{modes.omega[k]:.1f} rad/s\n({modes.frequency_hz[k]:.2f} Hz{zeta})")
        for s, (r, curve) in enumerate(curves):
            station = system.attachments[s].station
            where = f"grain at station {station}" if grain else f"slice bonded at {station}"
            ax_p.plot(r, curve / scale, label=where)
        ax_p.axhline(0.0, color="k", lw=0.4)
    axes[-1, 0].set_xlabel("vehicle station x [m]  (orange: propellant bonds)")
    axes[-1, 1].set_xlabel("propellant radius r [m]")
    axes[0, 0].set_title("vehicle rotation θ (normalized)")
    axes[0, 1].set_title("propellant rotation φ = ρ/r")
    if len(chains) > 1:
        axes[0, 0].legend(fontsize=6, ncol=2, title="branch", title_fontsize=6)
    if len(system.attachments) > 1:
        axes[0, 1].legend(fontsize=7)
    fig.suptitle(_title(title or f"System modes, {modes.assumption} propellant ({modes.method})"))
    return _save(fig, path, 120)


def plot_bode(fr, path: str | Path, title: str = "") -> Path:
    """Magnitude and phase of a :class:`response.frequency.FrequencyResponse`, laws overlaid; each law's
    system frequencies (undamped modes, or damped poles) dotted at their frequency in Hz.

    Parameters
    ----------
    fr : FrequencyResponse
    path : str or Path
        The figure (.png, .svg or .pdf).
    title : str

    Returns
    -------
    Path
    """
    require(fr, FrequencyResponse, "fr", "frequency_response's result")
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(9, 7), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    f = fr.frequency_hz
    marks = {}
    for name, h in fr.response.items():
        c = color(name)
        ax_m.loglog(f, np.abs(h), color=c, label=name)
        ax_p.semilogx(f, np.degrees(np.unwrap(np.angle(h))), color=c)
        shown = [p.frequency_hz for p in fr.system[name] if f[0] <= p.frequency_hz <= f[-1]]
        for fp in shown:
            ax_m.axvline(fp, color=c, lw=0.5, ls=":", alpha=0.8)
        kind = "damped poles" if any(p.damping_ratio is not None for p in fr.system[name]) else "modes"
        marks[name] = f"{kind}: " + ", ".join(f"{fp:.1f}" for fp in shown[:8])
    ax_m.set_ylabel(f"|{fr.output} / {fr.input}|\n[{fr.unit}]")
    ax_m.legend(title="propellant", fontsize=8)
    ax_m.grid(True, which="both", alpha=0.3)
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    ax_p.grid(True, which="both", alpha=0.3)
    _plain_log_axis(ax_p.xaxis)
    ax_m.yaxis.set_major_formatter(FuncFormatter(_plain))
    text = "system frequencies (dotted) [Hz]:\n" + "\n".join(f"{k} {v}" for k, v in marks.items())
    ax_m.text(
        0.01,
        0.02,
        text,
        transform=ax_m.transAxes,
        fontsize=7,
        va="bottom",
        bbox={"facecolor": "white", "alpha": 0.8, "lw": 0},
    )
    ax_m.set_title(
        _title(
            f"{title}: {fr.output} per unit {fr.input}" if title else f"{fr.output} per unit {fr.input}", 80
        )
    )
    return _save(fig, path, 120)


def plot_time_histories(comparison, outputs: list[str], path: str | Path, title: str = "") -> Path:
    """One axes per output, the laws overlaid, plus the input torque on top.

    Parameters
    ----------
    comparison : Comparison
    outputs : list of str
        Output names, or per-slice quantities (their worst slice's).
    path : str or Path
    title : str

    Returns
    -------
    Path
    """
    _require_comparison(comparison)
    first = next(iter(comparison.results.values()))
    t = comparison.time
    fig, axes = plt.subplots(
        len(outputs) + 1,
        1,
        figsize=(9.5, 2.2 + 2.3 * len(outputs)),
        sharex=True,
        gridspec_kw={"height_ratios": [0.7] + [1.0] * len(outputs)},
    )
    axes[0].plot(t, first.history.input / 1e3, color="k", lw=0.8)
    axes[0].set_ylabel(f"{first.history.input_name}\n[kN·m]")
    for ax, output in zip(axes[1:], outputs, strict=True):
        for name, result in comparison.results.items():
            values, suffix = result.series(output)
            ax.plot(t, values, color=color(name), lw=0.9, label=name + suffix)
        label = "\n".join(textwrap.wrap(label_of(output), 22))
        ax.set_ylabel(f"{label}\n[{unit_of(first.model.outputs, output)}]", fontsize=8)
        ax.legend(title="propellant", fontsize=7, loc="upper right")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(_title(title))
    fig.align_ylabels(axes)
    return _save(fig, path, 110)


def plot_sweep(comparison, path: str | Path) -> Path:
    """Peak of the key outputs against chug frequency, per law, with the system frequencies marked.

    Parameters
    ----------
    comparison : Comparison
        Run with the sweep on.
    path : str or Path

    Returns
    -------
    Path
    """
    _require_comparison(comparison)
    sweep = comparison.sweep
    first = next(iter(comparison.results.values()))
    outputs = ["attach_accel", "propellant_interface_torque", "propellant_twist", "twist"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    low, high = sweep.band
    for ax, output in zip(axes.ravel(), outputs, strict=True):
        for name, peaks in sweep.peaks.items():
            f = sweep.frequency_hz[name]
            ax.plot(f, peaks[output], color=color(name), label=name, lw=1.0)
            k = int(np.argmax(peaks[output]))
            if peaks[output][k] > 0:  # a quantity zero everywhere (the rigid law's twist) has no worst case
                ax.plot(f[k], peaks[output][k], "v", color=color(name), ms=5)
            for p in comparison.results[name].system_frequencies:
                if low <= p.frequency_hz <= high:
                    ax.axvline(p.frequency_hz, color=color(name), lw=0.5, ls=":")
        worst = " (worst slice)" if output in sweep.worst_station.get(first.assumption, {}) else ""
        ax.set_title(f"peak {label_of(output)}{worst} [{unit_of(first.model.outputs, output)}]", fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("chug frequency [Hz]")
    axes[0, 0].legend(title="propellant", fontsize=8)
    chug = sweep.chug
    fig.suptitle(
        _title(
            f"{comparison.case.name}: chug-frequency sweep (amplitude {chug.amplitude:g} N·m, "
            f"{chug.ramp_cycles:g} ramp cycles, hold {chug.hold:g} s, decay {chug.decay:g} s); "
            "dotted: system frequencies; ▼ worst case",
            100,
        ),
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
        for label, values, c in (("G′", fit.storage, "tab:blue"), ("G″", fit.loss, "tab:red")):
            if values is not None:
                f_data = fit.frequency_hz / report.shift
                ax.loglog(f_data, values, "o", ms=2.5, color=c, alpha=0.5, label=f"{label} {fit.source}")
    ax.set_ylabel("modulus [Pa]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax_t.semilogx(f, g.imag / g.real, color="k")
    ax_t.set_ylabel("tan δ = G″/G′")
    ax_t.set_xlabel("frequency [Hz]")
    ax_t.grid(True, which="both", alpha=0.3)
    _plain_log_axis(ax_t.xaxis)
    temperature = "" if report.temperature_k is None else f" at {report.temperature_k - 273.15:.1f} °C"
    ax.set_title(f"{report.case.name}: Prony series{temperature} ({report.series.n_terms} terms)")
    return _save(fig, path, 110)


def plot_temperature_sweep(comparison, path: str | Path) -> Path:
    """Peak propellant twist and bond shear stress (worst slices) of the temperature-dependent law."""
    ts = comparison.temperatures
    celsius = ts.temperature_k - 273.15
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    panels = (
        ("propellant_twist", "peak propellant twist [rad]"),
        ("propellant_interface_shear_stress", "peak bond shear stress [Pa]"),
    )
    for ax, (key, label) in zip(axes, panels, strict=True):
        ax.plot(celsius, ts.peaks[key], "o-", color=color(ts.assumption))
        ax.set_xlabel("propellant temperature [°C]")
        ax.set_ylabel(label + " (worst slice)")
        ax.grid(True, alpha=0.3)
    fig.suptitle(
        _title(f"{comparison.case.name}: {ts.assumption} propellant against launch temperature (WLF shift)")
    )
    return _save(fig, path, 110)


def plot_exceedance(result, outputs: list[str], units: dict[str, str], path: str | Path) -> Path:
    """Exceedance curves of a dispersion study: the fraction of samples whose peak exceeds x, per law, one
    panel per output (log scale down to 1/N; the 3-sigma level 0.00135 dashed)."""
    fig, axes = plt.subplots(1, len(outputs), figsize=(4.6 * len(outputs), 3.9), squeeze=False)
    for ax, output in zip(axes[0], outputs, strict=True):
        for assumption in result.study.assumptions:
            values = np.sort(result.values(assumption, output))
            if values.size == 0:
                continue
            exceed = 1.0 - np.arange(values.size) / values.size  # P(X >= x_k), >= 1/N
            ax.step(values, exceed, where="post", color=color(assumption), label=assumption)
        ax.axhline(0.00135, color="k", lw=0.6, ls="--")
        ax.annotate(
            "3σ (0.135 %)", (0.02, 0.00135), xycoords=("axes fraction", "data"), va="bottom", fontsize=7
        )
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(FuncFormatter(_plain))
        ax.set_xlabel("\n".join(textwrap.wrap(f"peak {label_of(output)} [{units.get(output, '')}]", 40)))
        ax.set_ylabel("fraction of samples exceeding")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{result.study.case_name}: {len(result.samples)} samples, seed {result.study.seed}")
    return _save(fig, path, dpi=110)


def plot_sensitivity(correlations: dict, labels: list[str], path: str | Path) -> Path:
    """Rank correlation of each sampled input with each key output, per law.

    `correlations`: output -> law -> list of ρ (None: no variation) in the order of `labels`.
    """
    outputs = list(correlations)
    fig, axes = plt.subplots(
        1, len(outputs), figsize=(4.8 * len(outputs), 1.2 + 0.8 * len(labels)), squeeze=False
    )
    for ax, output in zip(axes[0], outputs, strict=True):
        by_assumption = correlations[output]
        width = 0.8 / max(len(by_assumption), 1)
        y = np.arange(len(labels))
        for k, (assumption, rho) in enumerate(by_assumption.items()):
            values = [np.nan if r is None else r for r in rho]
            ax.barh(y + k * width, values, height=width, color=color(assumption), label=assumption)
        ax.set_yticks(y + 0.4 - width / 2, labels, fontsize=8)
        ax.set_xlim(-1.05, 1.05)
        ax.axvline(0.0, color="k", lw=0.5)
        ax.set_xlabel("Spearman rank correlation")
        ax.set_title("\n".join(textwrap.wrap(f"peak {label_of(output)}", 35)), fontsize=9)
        ax.legend(fontsize=7)
    return _save(fig, path, dpi=110)


def plot_bond_stress(answers: list, path: str | Path, titles: list[str] | None = None) -> Path:
    """The solid grain's |τ_rθ| over the unrolled bonded face (θ around the case, x along the grain), one
    panel per law or case, its peak away from the ends marked (`answers`: BondStressAnswer; `titles`: one
    per panel, default the law)."""
    fig, axes = plt.subplots(1, len(answers), figsize=(5.5 * len(answers), 4.2), squeeze=False, sharey=True)
    titles = titles or [a.assumption for a in answers]
    for ax, answer, name in zip(axes[0], answers, titles, strict=True):
        s = answer.stress
        peak, x, theta = answer.peak
        # the colours span the face away from its ends: the singular end corners would take the whole scale
        levels = np.linspace(np.abs(s.stress).min() / 1e3, peak / 1e3, 21)
        art = ax.tricontourf(
            np.degrees(s.theta), s.x, np.abs(s.stress) / 1e3, levels=levels, cmap="viridis", extend="max"
        )
        ax.plot(np.degrees(theta), x, "w+", ms=12, mew=2)
        ax.set_xlabel("θ around the case [°]")
        ax.set_title(f"{name}: peak {peak / 1e3:.3g} kPa (+)", fontsize=10, color=color(answer.assumption))
        fig.colorbar(art, ax=ax, label="|τ_rθ| at the bond [kPa]")
    axes[0, 0].set_ylabel("x from the grain's aft end [m]")
    first = answers[0]
    fig.suptitle(
        _title(f"{first.case}: bond shear stress over the bonded face, steady state at "
               f"{first.frequency_hz:g} Hz, {first.amplitude:g} N·m input", 110),
        fontsize=10,
    )  # fmt: skip
    fig.tight_layout()
    return _save(fig, path, 110)


def plot_torque_diagram(diagrams: list, path: str | Path, title: str = "") -> Path:
    """Torque diagrams (:class:`response.loads.TorqueDiagram`), one panel each: every section's peak torque
    as a bar across its stations' x, per law, the envelope over the laws in black, its largest labelled.

    Parameters
    ----------
    diagrams : list of TorqueDiagram
    path : str or Path
    title : str

    Returns
    -------
    Path
    """
    from ..loads import TorqueDiagram  # here, as in _require_comparison

    require(diagrams, list | tuple, "diagrams", "a list of TorqueDiagram")
    for diagram in diagrams:
        require(diagram, TorqueDiagram, "diagrams", "a list of TorqueDiagram")
    fig, axes = plt.subplots(len(diagrams), 1, figsize=(11, 3.6 * len(diagrams) + 0.6), squeeze=False)
    for ax, diagram in zip(axes[:, 0], diagrams, strict=True):
        x = diagram.positions
        spans = [(x[s.a], x[s.b]) for s in diagram.sections]
        for law, peaks in [*diagram.peaks.items(), ("envelope", diagram.envelope)]:
            style = {"color": "k", "lw": 2.6, "alpha": 0.35} if law == "envelope" else {"color": color(law)}
            for k, (a, b) in enumerate(spans):
                ax.plot([a, b], [peaks[k], peaks[k]], solid_capstyle="butt", label=law if k == 0 else None,
                        **style)  # fmt: skip
        k = diagram.largest
        section = diagram.sections[k]
        ax.annotate(
            f"{section.label}: {diagram.envelope[k]:.3g} N·m ({diagram.governing[k]})",
            (0.5 * sum(spans[k]), diagram.envelope[k]),
            xytext=(0, 6),
            textcoords="offset points",
            ha="center",
            fontsize=8,
        )
        if (diagram.envelope > 0).all():  # a run that ends before its input starts has only zeros
            ax.set_yscale("log")
        ax.set_ylabel("peak section torque [N·m]")
        ax.set_title(f"from {diagram.what}", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=8, ncol=5)
    axes[-1, 0].set_xlabel("vehicle station x [m]  (each bar spans its section's two stations)")
    fig.suptitle(_title(title or "Torque diagram"), fontsize=10)
    return _save(fig, path, 110)


def plot_analog(answer, frequency_hz: np.ndarray, path: str | Path) -> Path:
    """Each slice's driving-point dynamic stiffness as an apparent inertia, |Z(ω)| / (ω² J_p) (1: the slice
    turning rigidly with its station), the analog's against the exact bonded annulus."""
    curves = answer.driving_point(frequency_hz)
    inertia = {s.station: s.slice_inertia for s in answer.analog.slices()}
    omega2 = (2 * np.pi * np.asarray(frequency_hz)) ** 2
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    law_color = color(answer.assumption)
    for k, (station, analog, exact) in enumerate(curves):
        scale = omega2 * inertia[station]
        if exact is not None:
            ax.semilogx(frequency_hz, np.abs(exact) / scale, color="0.6", lw=3.5,
                        label="exact bonded annulus (Bessel)" if k == 0 else None)  # fmt: skip
        ax.semilogx(frequency_hz, np.abs(analog) / scale, lw=1.2, color=law_color, alpha=1.0 - 0.2 * k,
                    label=f"analog, station {station}")  # fmt: skip
    ax.set_yscale("log")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|Z| / (ω² J_p): apparent inertia of the slice [-]")
    modes = len(answer.analog.slices()[0].oscillators) if curves else 0
    ax.set_title(
        _title(f"Mechanical analog, {answer.assumption}: {modes} modes a slice (dashpots left out)", 70)
    )
    ax.legend(fontsize=8)
    _plain_log_axis(ax.xaxis)
    ax.grid(True, which="both", alpha=0.3)
    return _save(fig, path, 130)


def plot_correlation(result, measured, model: np.ndarray, path: str | Path) -> Path:
    """The MAC matrix of the measured modes against the model's, and each channel's measured FRF over the
    model's (magnitude), the paired modes' frequencies marked."""
    channels = measured.channels
    fig, axes = plt.subplots(1, 1 + len(channels), figsize=(4.0 + 3.6 * len(channels), 3.8), squeeze=False)
    ax = axes[0, 0]
    image = ax.imshow(result.mac, vmin=0.0, vmax=1.0, cmap="viridis")
    ax.set_xlabel("model mode")
    ax.set_ylabel("measured mode")
    ax.set_xticks(range(result.mac.shape[1]), [f"{f:.1f}" for f in result.model_frequency_hz], fontsize=7)
    measured_hz = result.identified.frequency_hz[: result.mac.shape[0]]
    ax.set_yticks(range(result.mac.shape[0]), [f"{f:.1f}" for f in measured_hz], fontsize=7)
    for (i, j), value in np.ndenumerate(result.mac):
        ax.text(j, i, f"{value:.2f}", ha="center", va="center", fontsize=7, color="w" if value < 0.5 else "k")
    ax.set_title("MAC [Hz]")
    fig.colorbar(image, ax=ax, fraction=0.046)
    f = measured.frequency_hz
    units = {"angle": "rad/(N·m)", "rate": "rad/s/(N·m)", "accel": "rad/s²/(N·m)"}
    for k, channel in enumerate(channels):
        ax = axes[0, k + 1]
        ax.semilogy(f, np.abs(channel.values), color="0.3", lw=2.5, label="measured")
        ax.semilogy(f, np.abs(model[k]), color=color(result.assumption), lw=1.2, label="model")
        for frequency in result.model_frequency_hz:
            ax.axvline(frequency, color="0.8", lw=0.8, zorder=0)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"|{channel.name}| [{units[channel.quantity]}]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(_title(f"Test against model, {result.assumption}: {measured.source}", 110), fontsize=9)
    return _save(fig, path, 120)


def plot_update(result, path: str | Path) -> Path:
    """Each channel's measured FRF with the model's before and after an update (magnitude over phase)."""
    channels = result.measured.channels
    columns = min(len(channels), 4)
    rows = -(-len(channels) // columns)
    fig, axes = plt.subplots(
        2 * rows, columns, figsize=(3.6 * columns, 4.4 * rows), squeeze=False, sharex=True,
        gridspec_kw={"height_ratios": [2, 1] * rows},
    )  # fmt: skip
    f = result.measured.frequency_hz
    units = {"angle": "rad/(N·m)", "rate": "rad/s/(N·m)", "accel": "rad/s²/(N·m)"}
    curves = (
        ("measured", lambda k: channels[k].values, {"color": "0.3", "lw": 2.5}),
        ("model before", lambda k: result.initial_frf[k], {"color": "0.6", "lw": 1.0, "ls": "--"}),
        ("model after", lambda k: result.updated_frf[k], {"color": color(result.assumption), "lw": 1.2}),
    )
    for k, channel in enumerate(channels):
        top, bottom = axes[2 * (k // columns), k % columns], axes[2 * (k // columns) + 1, k % columns]
        after = result.updated_frf[k]
        reference = np.unwrap(np.angle(after))  # each phase drawn as its difference to this, unwrapped once
        for label, values, style in curves:
            h = values(k)
            top.semilogy(f, np.abs(h), label=label, **style)
            bottom.plot(f, np.degrees(reference + np.angle(h / after)), **style)
        top.set_ylabel(f"|{channel.name}| [{units[channel.quantity]}]", fontsize=8)
        bottom.set_ylabel("phase [deg]", fontsize=8)
        bottom.set_xlabel("frequency [Hz]")
        for ax in (top, bottom):
            ax.grid(True, which="both", alpha=0.3)
        top.legend(fontsize=7)
    for k in range(len(channels), rows * columns):
        axes[2 * (k // columns), k % columns].set_visible(False)
        axes[2 * (k // columns) + 1, k % columns].set_visible(False)
    fig.suptitle(_title(f"Update, {result.assumption}: {result.measured.source}", 110), fontsize=9)
    return _save(fig, path, 110)
