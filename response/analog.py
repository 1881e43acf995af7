"""The propellant's equivalent mechanical model for a GN&C simulation (``lvtorsion analog``): the table a
six-degree-of-freedom model is sized from, its JSON, and the analog's driving-point dynamic stiffness
against the exact bonded annulus (:func:`modal_model.statespace.dynamic_stiffness.bonded_slice`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from modal_model.case import Case
from modal_model.coupled.analog import GrainAnalog, MechanicalAnalog, mechanical_analog
from modal_model.errors import require
from modal_model.statespace.dynamic_stiffness import bonded_slice


@dataclass(frozen=True, eq=False)
class AnalogAnswer:
    """The analog of one law of a case, and what produced it (result object)."""

    case: Case
    assumption: str
    analog: MechanicalAnalog | GrainAnalog
    settings: dict = field(default_factory=dict)

    @property
    def multi_station(self) -> bool:
        return isinstance(self.analog, GrainAnalog)

    def record(self) -> dict:
        """The ``--json`` object (the keys of docs/GNC.md)."""
        head = {
            "case": self.case.name,
            "assumption": self.assumption,
            "temperature_K": self.case.temperature,
            "settings": self.settings,
        }
        if self.multi_station:
            g = self.analog
            return head | {
                "form": "craig-bampton: the grain's modes couple several stations (no inertias on springs)",
                "stations": list(g.stations),
                "static_inertia_kg_m2": g.static_inertia.tolist(),
                "static_stiffness_n_m_per_rad": g.static_stiffness.tolist(),
                "modes": [
                    {
                        "frequency_rad_s": float(w),
                        "participation_kg_0_5_m": part.tolist(),
                        "effective_inertia_kg_m2": np.outer(part, part).tolist(),
                    }
                    for w, part in zip(g.frequency, g.participation, strict=True)
                ],
            }
        return head | {
            "form": "inertias on springs",
            "stations": [_slice_record(s) for s in self.analog.slices()],
        }

    def rows(self) -> list[dict]:
        """One row per oscillator (and one per residual), for the CSV and markdown tables."""
        if self.multi_station:
            g = self.analog
            return [
                {
                    "mode": k + 1,
                    "frequency_hz": float(w / (2 * np.pi)),
                    "effective_inertia_trace_kg_m2": float(part @ part),
                    **{
                        f"participation_{s}_kg_0_5_m": float(v) for s, v in zip(g.stations, part, strict=True)
                    },
                }
                for k, (w, part) in enumerate(zip(g.frequency, g.participation, strict=True))
            ]
        rows = []
        for s in self.analog.slices():
            rows.append(
                {"station": s.station, "part": "residual (rigid)", "inertia_kg_m2": s.residual_inertia}
            )
            for k, m in enumerate(s.oscillators, start=1):
                rows.append(
                    {
                        "station": s.station,
                        "part": f"mode {k}",
                        "inertia_kg_m2": m.inertia,
                        "stiffness_n_m_per_rad": m.stiffness,
                        "frequency_hz": m.frequency_hz,
                        "damping_n_m_s_per_rad": m.damping,
                        "branches": len(m.branches),
                    }
                )
        return rows

    def driving_point(self, frequency_hz: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray | None]]:
        """Per slice: (station, the analog's Z(ω) without the ratio dashpots, the exact bonded annulus's at
        the law's G*(ω), or None where the law has none: the quasi-elastic law's modulus is per mode)."""
        if self.multi_station:
            return []
        system = self.case.require_system()
        law = system.law(self.assumption)
        omega = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
        g0 = system.propellant.shear_modulus
        modulus = law.complex_modulus(omega, g0) if law.deformable else None
        out = []
        analogs = {s.station: s for s in self.analog.slices()}
        for attachment, cylinder in zip(system.attachments, system.slices, strict=True):
            exact = None
            if modulus is not None:
                exact, _ = bonded_slice(cylinder, system.attachment_radius, omega, modulus)
            out.append(
                (
                    attachment.station,
                    analogs[attachment.station].dynamic_stiffness(omega, dashpots=False),
                    exact,
                )
            )
        return out


def _slice_record(s) -> dict:
    return {
        "station": s.station,
        "slice_inertia_kg_m2": s.slice_inertia,
        "residual_inertia_kg_m2": s.residual_inertia,
        "oscillators": [
            {
                "inertia_kg_m2": m.inertia,
                "stiffness_n_m_per_rad": m.stiffness,
                "frequency_rad_s": 2 * np.pi * m.frequency_hz,
                "damping_n_m_s_per_rad": m.damping,
            }
            | (
                {
                    "long_term_stiffness_n_m_per_rad": m.stiffness,
                    "branches": [{"stiffness_n_m_per_rad": k, "time_s": tau} for tau, k in m.branches],
                }
                if m.branches
                else {}
            )
            for m in s.oscillators
        ],
    }


def analog_answer(case: Case, assumption: str, *, propellant_modes: int | None = None) -> AnalogAnswer:
    """The equivalent mechanical model of `case` under `assumption`, with the case's damping, the slices in
    their exact fixed-interface modes (no residual vector: every oscillator is a mode).

    Parameters
    ----------
    case : Case
    assumption : str
        A law without its own loss (elastic, viscoelastic at its modes' frequencies, rigid).
    propellant_modes : int, optional
        Oscillators per slice (default: the case's).

    Returns
    -------
    AnalogAnswer
        ``.rows()`` the table, ``.record()`` the ``--json`` object (docs/GNC.md).
    """
    require(case, Case, "case", "a Case (load_case)")
    system = case.require_system()
    analog = mechanical_analog(system, assumption, propellant_modes=propellant_modes, damping=case.damping)
    settings = dict(analog.settings) | {
        "coupling_model": system.coupling_model,
        "damping": case.damping.describe(),
    }
    return AnalogAnswer(case, assumption, analog, settings)
