"""Internal loads of a comparison: the torque diagram (peak section torque along the vehicle, per law, with
the envelope over the laws) from the run and from the sweep's worst cases
(:mod:`modal_model.statespace.sections`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modal_model.errors import require
from modal_model.statespace.sections import Section

from .compare import Comparison


@dataclass(frozen=True, eq=False)
class TorqueDiagram:
    """Peak |section torque| per section and law (result object).

    Attributes
    ----------
    sections : tuple of Section
        In the vehicle's order.
    positions : dict
        Station -> axial position x [m] (a section spans its two stations' x).
    peaks : dict
        Law -> peak per section [N·m].
    what : str
        Where the peaks come from ("the run", "the sweep's worst case").
    at_hz : dict or None
        Law -> the chug frequency [Hz] of each section's worst case (the sweep's), or None (the run's).
    """

    sections: tuple[Section, ...]
    positions: dict[str, float]
    peaks: dict[str, np.ndarray]
    what: str
    at_hz: dict[str, np.ndarray] | None = None

    @property
    def envelope(self) -> np.ndarray:
        """The largest peak over the laws, per section [N·m]."""
        return np.max(np.stack(list(self.peaks.values())), axis=0)

    @property
    def governing(self) -> list[str]:
        """The law whose peak is the envelope, per section."""
        laws = list(self.peaks)
        return [laws[k] for k in np.argmax(np.stack(list(self.peaks.values())), axis=0)]

    @property
    def largest(self) -> int:
        """Index of the section with the largest envelope."""
        return int(np.argmax(self.envelope))

    def record(self) -> dict:
        """Plain data: per section its stations, x span, each law's peak, the envelope and its law."""
        rows = []
        for k, s in enumerate(self.sections):
            row = {
                "section": s.label,
                "output": s.name,
                "x_m": [self.positions[s.a], self.positions[s.b]],
                "peak_n_m": {law: float(p[k]) for law, p in self.peaks.items()},
                "envelope_n_m": float(self.envelope[k]),
                "governed_by": self.governing[k],
            }
            if self.at_hz is not None:
                row["at_hz"] = {law: float(f[k]) for law, f in self.at_hz.items()}
            rows.append(row)
        return {"from": self.what, "sections": rows}


def _sections(comparison) -> tuple[Section, ...]:
    model = next(iter(comparison.results.values())).model
    return tuple(o.section for o in model.outputs if o.section is not None)


def _positions(comparison) -> dict[str, float]:
    return {s.name: s.position for s in comparison.case.vehicle.stations}


def run_torque_diagram(comparison) -> TorqueDiagram:
    """The peak of every section's torque over the run, per law.

    Parameters
    ----------
    comparison : Comparison

    Returns
    -------
    TorqueDiagram
    """
    require(comparison, Comparison, "comparison", "run_comparison's result")
    sections = _sections(comparison)
    peaks = {
        law: np.array([np.abs(r.history.outputs[s.name]).max() for s in sections])
        for law, r in comparison.results.items()
    }
    return TorqueDiagram(sections, _positions(comparison), peaks, "the run")


def sweep_torque_diagram(comparison) -> TorqueDiagram:
    """Every section's worst case over the chug sweep, per law, with its chug frequency.

    Parameters
    ----------
    comparison : Comparison
        Run with the sweep on.

    Returns
    -------
    TorqueDiagram
    """
    require(comparison, Comparison, "comparison", "run_comparison's result")
    sweep = comparison.sweep
    sections = _sections(comparison)
    peaks, at = {}, {}
    for law in sweep.peaks:
        found = [sweep.worst_case(law, s.name) for s in sections]
        peaks[law] = np.array([w["peak"] for w in found])
        at[law] = np.array([w["at_hz"] for w in found])
    return TorqueDiagram(sections, _positions(comparison), peaks, "the sweep's worst case", at)
