"""Text and JSON renderings of system modes (``lvtorsion system``)."""

from __future__ import annotations

import json
from dataclasses import dataclass

from modal_model import Case
from modal_model.coupled.coupling import SystemModes
from modal_model.coupled.poles import poles
from modal_model.errors import require
from modal_model.statespace.model import TorsionStateSpace


def records(modes: SystemModes) -> list[dict]:
    """One dict per system mode with the names of the JSON contract."""
    return [
        {
            "index": i,
            "omega_rad_s": float(modes.omega[i]),
            "frequency_hz": float(modes.frequency_hz[i]),
            "rigid_body": bool(modes.rigid[i]),
        }
        for i in range(modes.n_modes)
    ]


def to_json(case: Case, modes: SystemModes, count: int) -> str:
    """The ``--json`` object: case, assumption, method, settings and the lowest `count` modes."""
    return json.dumps(
        {
            "case": case.name,
            "assumption": modes.assumption,
            "method": modes.method,
            "settings": modes.settings,
            "modes": records(modes)[:count],
        },
        indent=2,
    )


def to_table(case: Case, modes: SystemModes, count: int) -> str:
    """A readable table of the lowest `count` system modes."""
    settings = ", ".join(
        f"{k.replace('_', ' ')} { ({True: 'yes', False: 'no'}.get(v, v) if isinstance(v, bool) else v) }"
        for k, v in modes.settings.items()
        if k != "method"
    )
    lines = [
        f"System modes: {case.name} ({case.title})",
        f"assumption {modes.assumption}, method {modes.method}" + (f" ({settings})" if settings else ""),
        "",
        f"{'index':>5} {'omega [rad/s]':>14} {'f [Hz]':>12}  note",
    ]
    for row in records(modes)[:count]:
        note = "rigid roll" if row["rigid_body"] else ""
        lines.append(f"{row['index']:>5d} {row['omega_rad_s']:>14.4f} {row['frequency_hz']:>12.4f}  {note}")
    return "\n".join(lines)


def poles_records(model: TorsionStateSpace, count: int) -> tuple[list[dict], dict]:
    """A lossy law's poles: the rigid roll and the lowest `count` − 1 oscillatory pairs (the system's modes,
    with their damping), and a summary of the real relaxation poles."""
    rows, relax = [], []
    for p in poles(model):
        if p.kind == "relaxation":
            relax.append(p.omega_n)
        elif len(rows) < count:
            rows.append(
                {
                    "index": len(rows),
                    "omega_rad_s": p.omega_n,
                    "frequency_hz": p.frequency_hz,
                    "damping_ratio": p.damping_ratio,
                    "rigid_body": p.kind == "rigid roll",
                }
            )
    summary = {
        "count": len(relax),
        "min_rad_s": min(relax, default=None),
        "max_rad_s": max(relax, default=None),
    }
    return rows, summary


def poles_json(case: Case, model: TorsionStateSpace, count: int) -> str:
    """``lvtorsion system --assumption prony --json``: the same keys as the modes, plus damping."""
    rows, relax = poles_records(model, count)
    return json.dumps(
        {
            "case": case.name,
            "assumption": model.assumption,
            "method": "damped poles",
            "settings": model.record(),
            "modes": rows,
            "relaxation_poles": relax,
        },
        indent=2,
        default=str,
    )


def poles_table(case: Case, model: TorsionStateSpace, count: int) -> str:
    rows, relax = poles_records(model, count)
    lines = [
        f"System poles: {case.name} ({case.title})",
        f"{model.law.label}: damped by its own loss; vehicle undamped; the full model's poles",
        "",
        f"{'index':>5} {'omega_n [rad/s]':>16} {'f [Hz]':>12} {'zeta':>8}  note",
    ]
    for row in rows:
        zeta = "-" if row["damping_ratio"] is None else f"{row['damping_ratio']:.4f}"
        note = "rigid roll" if row["rigid_body"] else ""
        lines.append(
            f"{row['index']:>5d} {row['omega_rad_s']:>16.4f} {row['frequency_hz']:>12.4f} {zeta:>8}  {note}"
        )
    if relax["count"]:
        lines.append(
            f"and {relax['count']} real relaxation poles from {relax['min_rad_s']:.4g} to "
            f"{relax['max_rad_s']:.4g} rad/s"
        )
    return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class SystemAnswer:
    """What ``lvtorsion system`` and ``modes`` show (result object): the undamped modes of a law without
    loss of its own, or the full undamped-vehicle model of one that damps itself (its poles), and the
    warnings the solve raised."""

    case: Case
    assumption: str
    modes: SystemModes | None = None
    model: TorsionStateSpace | None = None
    warnings: tuple[str, ...] = ()


def system_answer(
    case: Case, assumption: str, options=None, *, method: str | None = None, stress_constraint: bool = False
) -> SystemAnswer:
    """The system's frequencies for one law, with every option acting or refused.

    Parameters
    ----------
    case : Case
    assumption : str
    options : ModelOptions, optional
        Its basis, modes and undamped act; the others are refused.
    method : {"primal", "lagrange", "fe"} or None
        The coupled eigenproblem's solution (``lvtorsion system --method``; None: primal).
    stress_constraint : bool
        Also impose the report's stress-continuity multiplier (``--stress-constraint``; for comparison
        only: it pins the vehicle at the attachment).

    Returns
    -------
    SystemAnswer
    """
    require(case, Case, "case", "a Case (load_case)")
    import dataclasses
    import warnings

    from modal_model import InputError
    from modal_model.coupled.coupling import StressConstraintWarning, couple
    from modal_model.models import ModelOptions, torsion_model
    from modal_model.statespace.reduction import NONE

    options = ModelOptions() if options is None else options
    law = case.require_system().law(assumption)
    if law.own_loss:
        for flag, given in (("--method", method is not None), ("--stress-constraint", stress_constraint)):
            if given:
                raise InputError(
                    flag,
                    f"{assumption} damps itself: its poles come from the state space, not from an "
                    "undamped solve",
                )
        model = torsion_model(case, assumption, dataclasses.replace(options, undamped=True, reduction=NONE))
        return SystemAnswer(case, assumption, model=model)
    if not law.deformable and method not in (None, "primal"):
        raise InputError(
            "--method", f"the {assumption} propellant has no propellant coordinates to solve for"
        )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StressConstraintWarning)
        modes = couple(
            case.require_system(),
            assumption,
            basis=options.basis or case.basis,
            method=method or "primal",
            propellant_modes=options.propellant_modes,
            vehicle_modes_count=options.vehicle_modes,
            stress_constraint=stress_constraint,
        )
    return SystemAnswer(case, assumption, modes=modes, warnings=tuple(str(w.message) for w in caught))


def render(answer: SystemAnswer, count: int, *, json_output: bool) -> str:
    if answer.model is not None:
        return (poles_json if json_output else poles_table)(answer.case, answer.model, count)
    return (to_json if json_output else to_table)(answer.case, answer.modes, count)


def mode_shapes(answer: SystemAnswer) -> SystemModes:
    """The shapes to draw: the undamped modes, or the damped (complex) modes of a lossy law.

    Parameters
    ----------
    answer : SystemAnswer
        :func:`system_answer`'s.

    Returns
    -------
    SystemModes
        What :func:`response.report.plots.plot_system_modes` draws.
    """
    require(answer, SystemAnswer, "answer", "system_answer's result")
    from modal_model.coupled.poles import complex_modes

    if answer.modes is not None:
        return answer.modes
    return complex_modes(answer.model, answer.case.require_system())


def title(answer: SystemAnswer) -> str:
    law = answer.case.require_system().law(answer.assumption)
    kind = "damped modes (natural frequency, damping ratio)" if law.own_loss else "undamped modes"
    return f"{answer.case.title}: {law.label} propellant, {kind}"
