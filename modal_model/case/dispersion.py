"""``[dispersion]``: a study's defaults (the command line wins field by field)."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError
from .keys import Key, Table

DISPERSION = Table(
    "dispersion",
    "A Monte Carlo study of the chug response (lvtorsion dispersion).",
    (
        Key("samples", "number of samples", kind="number", default="100", allowed="an integer >= 1"),
        Key("seed", "random seed", kind="number", default="0", allowed="an integer >= 0"),
        Key(
            "vary",
            'the varied fields, ["FIELD=DIST(A, B)", ...]',
            kind="array",
            default="none",
            allowed="normal(MEAN, SD), uniform(LOW, HIGH), lognormal(MEDIAN, FACTOR)",
        ),
    ),
)
TABLES = (DISPERSION,)


@dataclass(frozen=True)
class DispersionSection:
    samples: int | None = None
    seed: int | None = None
    vary: tuple[str, ...] = ()


def read(table: object) -> DispersionSection:
    table = DISPERSION.check(table)
    vary = table.get("vary", [])
    if not isinstance(vary, list) or not all(isinstance(v, str) for v in vary):
        raise InputError("dispersion.vary", "must be a list of strings FIELD=DIST(A, B)")
    samples, seed = table.get("samples"), table.get("seed")
    if samples is not None and (isinstance(samples, bool) or not isinstance(samples, int) or samples < 1):
        raise InputError("dispersion.samples", f"must be an integer >= 1; got {samples!r}")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise InputError("dispersion.seed", f"must be an integer >= 0; got {seed!r}")
    return DispersionSection(samples, seed, tuple(vary))


def write(section: DispersionSection) -> dict:
    out: dict = {"vary": list(section.vary)}
    if section.samples is not None:
        out["samples"] = section.samples
    if section.seed is not None:
        out["seed"] = section.seed
    return out
