"""A case's state-space models: the options every model-building command shares, and the one function that
builds a case's model for one propellant law with them (full, then reduced as the case or the options say).
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass

from .case import Case
from .case.chug import CHUG_FREQUENCY_HZ
from .coupled.damping import UNDAMPED
from .errors import InputError, did_you_mean, require
from .statespace.model import RIGID_ROLL, TorsionStateSpace, to_statespace
from .statespace.ports import Signals
from .statespace.reduction import NONE, Reduction, reduce_model


@dataclass(frozen=True, kw_only=True)
class ModelOptions:
    """How a command builds a case's models; None means the case's own setting (the command line's
    model options, docs/PYTHON.md has the table).

    Attributes
    ----------
    basis : {"fixed-interface", "free-free"} or None
    propellant_modes, vehicle_modes : int or None
        Shear modes per slice (grain modes for the continuum), vehicle modes (default: all).
    rigid_roll : {"keep", "exclude"}
    undamped : bool
        Every damping zero (the report's undamped system).
    reduction : Reduction, float, "none" or None
        A tolerance is ``Reduction(tolerance=...)``, "none" the full model; None: the case's
        ``[reduction]`` (default: tolerance 1e-6), which an undamped model, having no finite Gramians,
        skips (the record says so); given explicitly it must apply.
    section_torques : bool
        The torque of every vehicle section among the outputs (:mod:`modal_model.statespace.sections`).
    attachment : str or None
        The station of the ``attach_*`` outputs and the twist (None: the first propellant slice's).
    """

    basis: str | None = None
    propellant_modes: int | None = None
    vehicle_modes: int | None = None
    rigid_roll: str = "keep"
    undamped: bool = False
    reduction: Reduction | None = None
    section_torques: bool = False
    attachment: str | None = None

    def __post_init__(self) -> None:
        r = self.reduction
        if isinstance(r, str) and r.strip().lower() == "none":
            object.__setattr__(self, "reduction", NONE)
        elif isinstance(r, numbers.Real) and not isinstance(r, bool):
            object.__setattr__(self, "reduction", Reduction(tolerance=float(r)))
        elif r is not None and not isinstance(r, Reduction):
            raise InputError("reduction", f'must be a Reduction, a tolerance in (0, 1) or "none"; got {r!r}')
        if self.rigid_roll not in RIGID_ROLL:
            raise InputError("rigid_roll", f"must be one of {', '.join(RIGID_ROLL)}; got {self.rigid_roll!r}")

    def describe(self) -> dict:
        return {
            "basis": self.basis,
            "propellant_modes": self.propellant_modes,
            "vehicle_modes": self.vehicle_modes,
            "rigid_roll": self.rigid_roll,
            "undamped": self.undamped,
            "section_torques": self.section_torques,
            "attachment": self.attachment,
        }

    def effective(self, record: dict) -> dict:
        """:meth:`describe` with what the case chose where these options leave it (None), read from a
        model's :meth:`~modal_model.statespace.model.TorsionStateSpace.record`: the values that acted."""
        out = self.describe()
        acted = {
            "basis": record.get("basis"),
            "propellant_modes": record.get("propellant_modes", record.get("grain_modes")),  # grain: its own
            "vehicle_modes": record.get("vehicle_modes"),
            "attachment": record.get("attach_station"),
        }
        return out | {key: value for key, value in acted.items() if out[key] is None}

    def signals(self, case: Case) -> Signals:
        """The case's signals with these options' attachment station and section torques."""
        signals = case.require_signals()
        if self.attachment is not None:
            stations = case.vehicle.names
            if self.attachment not in stations:
                raise InputError(
                    "attachment",
                    f"unknown station {self.attachment!r}{did_you_mean(self.attachment, stations)}",
                )
        return dataclasses.replace(signals, attachment=self.attachment, section_torques=self.section_torques)


FULL = ModelOptions(reduction=NONE)


def full_torsion_model(case: Case, assumption: str, options: ModelOptions | None = None) -> TorsionStateSpace:
    """The case's full (modal, unreduced) model for one propellant law.

    Parameters
    ----------
    case : Case
    assumption : str
        The propellant law: one of ``case.assumptions()`` (elastic, viscoelastic, prony, rigid).
    options : ModelOptions, optional
        How it is built; its reduction does not act here.

    Returns
    -------
    TorsionStateSpace
    """
    options = FULL if options is None else options
    require(case, Case, "case", "a Case (load_case)")
    require(options, ModelOptions, "options", "a ModelOptions")
    return to_statespace(
        case.require_system(),
        assumption,
        options.signals(case),
        UNDAMPED if options.undamped else case.damping,
        basis=case.basis if options.basis is None else options.basis,
        propellant_modes=options.propellant_modes,
        vehicle_modes_count=options.vehicle_modes,
        rigid_roll=options.rigid_roll,
        case=case.name,
    )


def torsion_model(case: Case, assumption: str, options: ModelOptions | None = None) -> TorsionStateSpace:
    """The case's model for one propellant law, as every command builds it: the full model, then reduced as
    the options or the case's ``[reduction]`` say. Its settings record what produced it, temperature and
    undamped included.

    Parameters
    ----------
    case : Case
        :func:`~modal_model.case.load_case` of a built-in name or a file, changed by its ``with_*`` methods.
    assumption : str
        The propellant law: one of ``case.assumptions()`` (elastic, viscoelastic, prony, rigid).
    options : ModelOptions, optional
        What the command line's model options set (None: the case's settings); reduced by the case's
        ``[reduction]`` (default: balanced truncation to 1e-6 of every output's peak gain) unless
        ``ModelOptions(reduction="none")``.

    Returns
    -------
    TorsionStateSpace
        ``.ss`` is its ``control.StateSpace``; ``.record()`` what produced it.
    """
    options = ModelOptions() if options is None else options
    full = full_torsion_model(case, assumption, options)
    extra = {"undamped": options.undamped}
    if full.law.temperature_dependent and case.temperature is not None:
        extra["temperature_k"] = case.temperature
    full = _with_settings(full, extra)
    explicit = options.reduction is not None or "reduction" in case.sections
    reduction = options.reduction if options.reduction is not None else case.reduction
    chug_hz = case.chug.get("frequency", CHUG_FREQUENCY_HZ)
    if not explicit and reduction.active:
        try:
            return reduce_model(full, reduction, chug_hz)
        except InputError as exc:  # the default, where it cannot act: said in the record
            return _with_settings(full, {"reduction": {"method": "none", "why": exc.message}})
    if not reduction.active:
        return _with_settings(full, {"reduction": {"method": "none"}})
    return reduce_model(full, reduction, chug_hz)


def _with_settings(model: TorsionStateSpace, extra: dict) -> TorsionStateSpace:
    return dataclasses.replace(model, settings=model.settings | extra)


def case_models(case: Case, options: ModelOptions | None = None) -> dict[str, TorsionStateSpace]:
    """Assumption -> model, for every propellant law the case has data for.

    Parameters
    ----------
    case : Case
    options : ModelOptions, optional
        As :func:`torsion_model`'s.

    Returns
    -------
    dict
        Law name -> :class:`~modal_model.statespace.model.TorsionStateSpace`.
    """
    require(case, Case, "case", "a Case (load_case)")
    return {a: torsion_model(case, a, options) for a in case.assumptions()}
