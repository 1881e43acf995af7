"""The coupled model written as a NASTRAN deck: SOL 103 (modes), 111 (modal frequency response to a unit
torque at the input station) or 112 (the chug transient), for any NASTRAN-family solver.

What goes in (SI throughout: kg, m, s, N; every card in large field, thirteen significant digits):

* the vehicle as its torsion stick: one GRID per station on the axis (x) with every component but the roll
  fixed (PS 12356), CONM2 roll inertias, CELAS2 springs; a vehicle read from a deck keeps its grid ids. Its
  damping (discrete dampers and modal damping, one matrix on the stations) is DMIG B2GG (SOL 111/112).
* slices: the equivalent mechanical model (:mod:`modal_model.coupled.analog`): per propellant mode one
  grid with only the roll free (a "scalar point" every solver accepts: MYSTRAN refuses component 0 on an
  SPOINT, MSC requires it), its effective inertia (CONM2) on a CELAS2 to the station, its damping a CDAMP2;
  the residual inertia on the station. Elastic and rigid exactly; the quasi-elastic law at each mode's
  frozen modulus. The Prony law (SOL 111 only: its modulus depends on frequency) as one CBUSH per mode,
  its stiffness and damping against frequency in PBUSHT tables (TABLED1), exact at every frequency.
* the continuum and solid grains: their Craig–Bampton superelement as DMIG K2GG, M2GG (and B2GG) on the
  station grids and one roll-only grid per grain coordinate (MYSTRAN ignores DMIG: such decks run in MSC,
  NX or NASTRAN-95).
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass, field

import numpy as np

from modal_model import InputError
from modal_model.case import Case
from modal_model.coupled.analog import MechanicalAnalog, analog_of
from modal_model.coupled.assembly import assemble
from modal_model.coupled.damping import vehicle_damping_matrix
from modal_model.errors import require

from .frequency import read_band
from .run import run_length
from .signals import Chug

SOLUTIONS = (103, 111, 112)
_ROLL, _FIXED = "4", "12356"


def large(name: str, fields: list) -> list[str]:
    """One card in large field: ``NAME*`` and four 16-character fields a line, ``*`` continuations (their
    markers matched by :func:`with_markers`)."""
    text = [_field(v) for v in fields]
    lines = []
    for start in range(0, max(len(text), 1), 4):
        head = f"{name}*" if start == 0 else "*"
        lines.append(head.ljust(8) + "".join(t.rjust(16) for t in text[start : start + 4]))
    return lines


def with_markers(lines: list[str]) -> list[str]:
    """Every continuation named: field 10 of a line and field 1 of the next carry the same ``*<n>`` (the
    solvers that sort the bulk data, NASTRAN-95 among them, need them; the others accept them)."""
    out = list(lines)
    count = 0
    for k in range(len(out) - 1):
        if out[k + 1].startswith("*") and not out[k].startswith("$"):
            count += 1
            marker = f"*{count:X}"
            out[k] = out[k].ljust(72) + marker
            out[k + 1] = marker.ljust(8) + out[k + 1][8:]
    return out


def _field(value) -> str:
    if value is None or value == "":
        return ""
    if isinstance(value, (int, np.integer)) or isinstance(value, str):
        return str(value)
    return _real(float(value))


def _real(value: float) -> str:
    """The most digits a 16-character field holds: NASTRAN's exponent without the E (``1.234567890123+6``)."""
    for decimals in range(12, 0, -1):
        mantissa, exponent = f"{value:.{decimals}E}".split("E")
        text = f"{mantissa}{int(exponent):+d}"
        if len(text) <= 16:
            return text
    raise ValueError(value)


@dataclass(frozen=True, eq=False)
class NastranDeck:
    """A written deck (result object): its text, the grid of each station and of each propellant
    coordinate, and the settings that produced it."""

    text: str
    sol: int
    assumption: str
    grids: dict[str, int]
    propellant_grids: tuple[int, ...]
    settings: dict = field(default_factory=dict)


class _Writer:
    def __init__(self) -> None:
        self.bulk: list[str] = []
        self.eid = 0
        self.bushes: list = []  # Prony modes: (grid, station grid, mode), written with the frequencies

    def element(self) -> int:
        self.eid += 1
        return self.eid

    def card(self, name: str, fields: list) -> None:
        self.bulk += large(name, fields)

    def grid(self, gid: int, x: float) -> None:
        self.card("GRID", [gid, "", x, 0.0, 0.0, "", _FIXED])

    def inertia(self, gid: int, value: float) -> None:
        self.card("CONM2", [self.element(), gid, "", 0.0, 0.0, 0.0, 0.0, "", value])

    def scalar(self, name: str, value: float, a: int, b: int) -> None:
        self.card(name, [self.element(), value, a, _ROLL, b, _ROLL])

    def dmig(self, name: str, matrix: np.ndarray, grids: list[int]) -> bool:
        """A symmetric DMIG (upper triangle by columns); False when it is all zero."""
        if not np.any(matrix):
            return False
        self.card("DMIG", [name, 0, 6, 2, 0, "", "", ""])
        for j, gj in enumerate(grids):
            entries: list = [name, gj, _ROLL, ""]
            for i in range(j + 1):
                if matrix[i, j] != 0.0:
                    entries += [grids[i], _ROLL, float(matrix[i, j]), ""]
            if len(entries) > 4:
                self.card("DMIG", entries)
        return True


def station_grids(names: list[str]) -> dict[str, int]:
    """Station -> grid id: its own where every name is a grid id (a vehicle read from a deck), else 1.."""
    if all(n.isdigit() and int(n) > 0 for n in names):
        return {n: int(n) for n in names}
    return {n: k for k, n in enumerate(names, start=1)}


def nastran_deck(
    case: Case,
    assumption: str,
    *,
    sol: int = 103,
    propellant_modes: int | None = None,
    frequency_hz: tuple | None = None,
    points: int = 400,
    chug: Chug | None = None,
    duration: float | str = 2.0,
    step: float | str = 5e-4,
) -> NastranDeck:
    """The deck for one law of `case` (see the module docstring).

    Parameters
    ----------
    case : Case
    assumption : str
        The propellant law (one without its own loss for SOL 103 and 112).
    sol : {103, 111, 112}
    propellant_modes : int, optional
        The grain's fixed-interface modes.
    frequency_hz : (low, high), optional
        SOL 111's band [Hz] or with units (default: half the lowest to 1.5 times the eighth system
        frequency), `points` log-spaced frequencies.
    chug, duration, step
        SOL 112's torque history [N·m], its length and time step [s] (or with units).

    Returns
    -------
    NastranDeck
        Its ``text`` is the deck.
    """
    require(case, Case, "case", "a Case (load_case)")
    if sol not in SOLUTIONS:
        raise InputError("--sol", f"must be one of {', '.join(map(str, SOLUTIONS))}; got {sol}")
    duration, step = run_length(duration, step)
    frequency_hz = None if frequency_hz is None else read_band(frequency_hz, "frequency")
    system = case.require_system()
    signals = case.require_signals() if sol != 103 else case.signals
    law = system.law(assumption)
    if law.own_loss and sol != 111:
        raise InputError(
            "--sol",
            f"the {assumption} law's modulus depends on frequency: it has no real modes (SOL 103) and no "
            "transient with constant matrices (SOL 112); write it for SOL 111, or use the elastic or "
            "quasi-elastic law",
        )
    damping = case.damping
    model = assemble(
        system, assumption, "fixed-interface", propellant_modes=propellant_modes, damping=damping
    )
    names = system.vehicle.names
    grids = station_grids(names)
    w = _Writer()
    positions = system.vehicle.positions
    for name, x in zip(names, positions, strict=True):
        w.grid(grids[name], x)
    first = 10 ** (len(str(max(grids.values()))))  # propellant grids: the next power of ten on
    bare = system.vehicle
    vehicle_damping = vehicle_damping_matrix(bare, damping)
    if system.coupling_model == "slices":
        analog = analog_of(model, system)
        inertia = analog.station_inertia
        extra = _slices(w, analog, grids, first, positions, sol)
    else:
        if law.own_loss:
            raise InputError(
                "--assumption",
                f"the {system.coupling_model} grain's {assumption} law would need matrices that change with "
                "frequency: DMIG cannot hold them",
            )
        inertia = bare.inertias
        extra = _superelement(w, model, bare, vehicle_damping, names, grids, first, positions, sol)
    for name, value in zip(names, inertia, strict=True):
        if value > 0.0:
            w.inertia(grids[name], value)
    for s in bare.springs:
        w.scalar("CELAS2", s.stiffness, grids[s.a], grids[s.b])
    station_ids = [grids[n] for n in names]
    has_vehicle_damping = sol != 103 and w.dmig("BVEH", vehicle_damping, station_ids)
    matrices = extra | ({"B2GG": ["BVEH"]} if has_vehicle_damping else {})
    dof = len(station_ids) + len(extra.get("grids", ()))
    control, solution = ["METHOD = 1"], large("EIGR", [1, "GIV", "", "", "", dof, "", "", "MASS"])
    if sol == 103:
        control.append("DISPLACEMENT = ALL")
    elif sol == 111:
        band = frequency_hz or _default_band(model)
        if not 0.0 < band[0] < band[1]:
            raise InputError(
                "--frequency-range", f"must be 0 < LOW < HIGH; got {band[0]:g} Hz, {band[1]:g} Hz"
            )
        more, lines = _frequency_response(w, grids[signals.input_station], (*band, points))
        control, solution = control + more, solution + lines
    else:
        more, lines = _transient(grids[signals.input_station], chug or Chug(), duration, step)
        control, solution = control + more, solution + lines
    settings = {
        "tool": "lvtorsion",
        "case": case.source,
        "assumption": assumption,
        "sol": sol,
        "temperature_K": case.temperature,
        "coupling_model": system.coupling_model,
        "propellant_coordinates": model.size - len(names),
        "damping": damping.describe(),
    } | {k: v for k, v in model.settings.items() if k != "basis"}
    text = _assemble_text(case, settings, grids, sol, control, matrices, solution + w.bulk)
    return NastranDeck(
        text=text,
        sol=sol,
        assumption=assumption,
        grids=grids,
        propellant_grids=tuple(extra.get("grids", ())),
        settings=settings,
    )


def _slices(w: _Writer, analog: MechanicalAnalog, grids, first, positions, sol: int) -> dict:
    """Each mode's grid, inertia, spring (or frequency-dependent bushing) and damper."""
    index = {s: k for k, s in enumerate(analog.stations)}
    ids = []
    for k, mode in enumerate(analog.modes):
        gid = first + k + 1
        ids.append(gid)
        station = grids[mode.station]
        w.grid(gid, positions[index[mode.station]])
        w.inertia(gid, mode.inertia)
        if mode.branches:
            w.bushes.append((gid, station, mode))  # its stiffness against frequency: PBUSHT
            continue
        w.scalar("CELAS2", mode.stiffness, gid, station)
        if mode.damping > 0.0 and sol != 103:
            w.scalar("CDAMP2", mode.damping, gid, station)
    return {"grids": ids}


def _superelement(w: _Writer, model, bare, vehicle_damping, names, grids, first, positions, sol) -> dict:
    """The grain's matrices less the bare vehicle's, as DMIG on the stations and its coordinates."""
    n = len(names)
    if not np.allclose(model.vehicle, np.eye(n, model.size)):
        raise InputError("--vehicle-modes", "a superelement deck needs the vehicle at all its stations")
    ids = [first + k + 1 for k in range(model.size - n)]
    x_mid = float(np.mean(positions))
    for gid in ids:
        w.grid(gid, x_mid)
    every = [grids[s] for s in names] + ids
    out: dict = {"grids": ids}
    parts = (
        ("M2GG", "MPROP", model.mass, bare.mass_matrix()),
        ("K2GG", "KPROP", model.stiffness, bare.stiffness_matrix()),
        ("B2GG", "BPROP", model.damping, vehicle_damping),
    )
    for control, name, matrix, own in parts:
        if control == "B2GG" and sol == 103:
            continue
        difference = matrix.copy()
        difference[:n, :n] -= own
        difference[np.abs(difference) < 1e-14 * np.abs(matrix).max()] = 0.0
        if w.dmig(name, 0.5 * (difference + difference.T), every):
            out[control] = [name]
    return out


def _frequency_response(w: _Writer, station: int, band) -> tuple[list[str], list[str]]:
    low, high, points = band
    bushes = w.bushes
    lines = large("FREQ2", [1, low, high, points - 1])
    lines += large("DAREA", [2, station, _ROLL, 1.0])
    lines += large("RLOAD1", [3, 2, "", "", 4])
    lines += large("TABLED1", [4, "", "", "", "", "", "", "", 0.0, 1.0, 1.0e6, 1.0, "ENDT"])
    f = np.geomspace(low, high, points)
    table = 100
    for gid, station_gid, mode in bushes:
        k = mode.dynamic_stiffness(2.0 * np.pi * f)
        pid = w.element()
        lines += large("CBUSH", [pid, pid, gid, station_gid, "", "", "", 0])
        lines += large("PBUSH", [pid, "K", "", "", "", mode.stiffness, "", ""])
        lines += large("PBUSHT", [pid, "K", "", "", "", table + 1, "", "", "B", "", "", "", table + 2])
        for tid, values in ((table + 1, k.real), (table + 2, k.imag / (2.0 * np.pi * f))):
            pairs = [v for fv, y in zip(f, values, strict=True) for v in (fv, y)]
            lines += large("TABLED1", [tid, "", "", "", "", "", "", "", *pairs, "ENDT"])
        table += 2
    return ["FREQUENCY = 1", "DLOAD = 3", "DISPLACEMENT(PHASE) = ALL"], lines


def _transient(station: int, chug: Chug, duration: float, step: float) -> tuple[list[str], list[str]]:
    n = round(duration / step)
    t = np.arange(n + 1) * step
    pairs = [v for tv, y in zip(t, chug.torque(t), strict=True) for v in (tv, y)]
    lines = large("TSTEP", [1, n, step, 1])
    lines += large("DAREA", [2, station, _ROLL, 1.0])
    lines += large("TLOAD1", [3, 2, "", 0, 4])
    lines += large("TABLED1", [4, "", "", "", "", "", "", "", *pairs, "ENDT"])
    return ["TSTEP = 1", "DLOAD = 3", "DISPLACEMENT = ALL"], lines


def _default_band(model) -> tuple[float, float]:
    from modal_model.coupled.coupled_model import undamped_modes

    omega, _ = undamped_modes(model)
    f = omega[1:] / (2.0 * math.pi)
    return 0.5 * f[0], 1.5 * f[min(7, f.size - 1)]


def _assemble_text(case, settings, grids, sol, control, matrices, bulk) -> str:
    temperature = settings["temperature_K"]
    notes = [
        f"lvtorsion: the coupled torsion model of case {case.name!r} ({case.source}) for NASTRAN",
        f"law {settings['assumption']}, SOL {sol}, temperature "
        + ("as the case's data" if temperature is None else f"{temperature:.2f} K"),
        "units SI (kg, m, s, N); roll about x: component 4 of every grid",
        "settings: " + ", ".join(f"{k}={v}" for k, v in settings.items() if k != "damping"),
        f"damping: {settings['damping']}",
        "stations: " + ", ".join(f"{n}=grid {g}" for n, g in grids.items()),
    ]
    header = [f"$ {line}" for note in notes for line in textwrap.wrap(note, 76, subsequent_indent="  ")]
    lines = [
        *header,
        f"SOL {sol}",
        "CEND",
        f"TITLE = lvtorsion {case.name} {settings['assumption']}",
        "ECHO = NONE",
        *control,
        *(f"{key} = {', '.join(names)}" for key, names in matrices.items() if key != "grids"),
        "BEGIN BULK",
        *with_markers(bulk),
        "ENDDATA",
    ]
    return "\n".join(lines) + "\n"
