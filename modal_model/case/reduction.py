"""``[reduction]``: how every command that builds a state space reduces it (the command line wins)."""

from __future__ import annotations

from ..errors import InputError
from ..statespace.reduction import DEFAULT_TOLERANCE, METHODS, NONE, Reduction
from .keys import Key, Table

REDUCTION = Table(
    "reduction",
    "Balanced reduction of the elastic part, the rigid roll kept exactly (docs/VALIDATION.md section 10).",
    (
        Key(
            "tolerance",
            "the smallest order whose measured error is at most this, relative to each output's "
            'peak gain; "none": the full model',
            kind="number",
            default=f"{DEFAULT_TOLERANCE:g}",
            allowed='(0, 1) or "none"',
        ),
        Key(
            "states",
            "a fixed number of states instead (the rigid roll's two included)",
            kind="number",
            allowed="an integer >= 1",
        ),
        Key(
            "method",
            "balanced truncation (keeps the full model's feedthrough) or singular perturbation (DC gain "
            "exact, a small feedthrough on every output)",
            kind="string",
            default='"truncate"',
            allowed=", ".join(f'"{m}"' for m in METHODS),
        ),
        Key(
            "bandwidth",
            "modes above it that cost the band at most half the tolerance leave the model (truncate: "
            "dropped; matchdc: their DC contribution kept), and the error is measured up to it (a frequency, "
            'in Hz or rad/s); "auto": ten times the larger of the chug and the sweep\'s top; "none": the '
            "whole response (docs/VALIDATION.md section 17)",
            "Hz",
            default='"auto"',
        ),
    ),
)
TABLES = (REDUCTION,)


def read(table: object) -> Reduction:
    table = REDUCTION.check(table)
    method = table.get("method", "truncate")
    band = table.get("bandwidth", "auto")  # Reduction reads the units
    if "states" in table and "tolerance" in table:
        raise InputError("reduction", "give tolerance or states, not both")
    if table.get("tolerance") == "none":
        for key in ("method", "bandwidth"):
            if key in table:
                raise InputError(f"reduction.{key}", 'does not apply with tolerance = "none"')
        return NONE
    try:
        if "states" in table:
            return Reduction(tolerance=None, states=table["states"], method=method, bandwidth=band)
        return Reduction(tolerance=table.get("tolerance", DEFAULT_TOLERANCE), method=method, bandwidth=band)
    except InputError as exc:
        raise InputError(
            exc.field if exc.field.startswith("reduction") else "reduction", exc.message
        ) from None


def write(reduction: Reduction) -> dict:
    if not reduction.active:
        return {"tolerance": "none"}
    out = {"method": reduction.method}
    band = reduction.bandwidth
    out["bandwidth"] = "none" if band is None else band if band == "auto" else f"{band!r} rad/s"
    return out | (
        {"states": reduction.states} if reduction.states is not None else {"tolerance": reduction.tolerance}
    )
