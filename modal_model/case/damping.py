"""``[damping]``: the vehicle's modal ratio and discrete dampers, and one propellant damping kind."""

from __future__ import annotations

from ..coupled.damping import (
    PROPELLANT_DAMPING,
    Coefficients,
    Damping,
    KelvinVoigt,
    LossModulus,
    ModalRatio,
    PropellantDamping,
)
from ..errors import InputError
from ..units import parse_quantity
from .keys import Key, Table, si

DAMPING = Table(
    "damping",
    "Damping (all absent: the report's undamped system; `--undamped` sets every value to zero).",
    (
        Key(
            "vehicle_ratio",
            "modal damping ratio of every elastic mode of the bare vehicle",
            kind="number",
            default="0",
            allowed="[0, 1)",
        ),
        Key("discrete_dampers", "include [[vehicle.dampers]]", kind="boolean", default="true"),
        Key(
            "propellant",
            "how the propellant is damped (a law with its own loss, prony, takes none)",
            kind="string",
            default='"none"',
            allowed=", ".join(f'"{k}"' for k in PROPELLANT_DAMPING),
        ),
        Key(
            "propellant_ratio",
            "with ratio: the damping ratio of every shear mode",
            kind="number",
            allowed="[0, 1)",
        ),
        Key("propellant_viscosity", "with kelvin-voigt: η_v of G* = G0 + iω η_v", "Pa*s"),
        Key(
            "propellant_coefficients",
            "with coefficients: the report's k_n of its free-free modes (eq 3-23), rigid rotation first",
            "N*s/m**2",
            kind="array",
        ),
    ),
)
TABLES = (DAMPING,)


def read(table: object) -> Damping:
    where = DAMPING.path
    table = DAMPING.check(table)
    kind = table.get("propellant", "none")
    if kind not in PROPELLANT_DAMPING:
        raise InputError(f"{where}.propellant", f"unknown {kind!r}; allowed: {', '.join(PROPELLANT_DAMPING)}")
    needs = {
        "ratio": "propellant_ratio",
        "kelvin-voigt": "propellant_viscosity",
        "coefficients": "propellant_coefficients",
    }
    for other, key in needs.items():
        if key in table and kind != other:
            raise InputError(
                f"{where}.{key}", f"applies with propellant = {other!r} only (propellant is {kind!r})"
            )
    if kind in needs and needs[kind] not in table:
        raise InputError(f"{where}.{needs[kind]}", f"missing (required with propellant = {kind!r})")
    propellant: PropellantDamping
    if kind == "ratio":
        propellant = ModalRatio(table["propellant_ratio"])
    elif kind == "kelvin-voigt":
        propellant = KelvinVoigt(
            parse_quantity(
                table["propellant_viscosity"], "Pa*s", f"{where}.propellant_viscosity", positive=False
            )
        )
    elif kind == "coefficients":
        values = table["propellant_coefficients"]
        if not isinstance(values, list) or not values:
            raise InputError(
                f"{where}.propellant_coefficients", "must be a non-empty array of strings with units"
            )
        propellant = Coefficients(
            tuple(
                parse_quantity(v, "N*s/m**2", f"{where}.propellant_coefficients[{i}]", positive=False)
                for i, v in enumerate(values)
            )
        )
    elif kind == "loss-modulus":
        propellant = LossModulus()
    else:
        propellant = PropellantDamping()
    dampers = table.get("discrete_dampers", True)
    if not isinstance(dampers, bool):
        raise InputError(f"{where}.discrete_dampers", f"must be true or false; got {dampers!r}")
    return Damping(
        vehicle_ratio=table.get("vehicle_ratio", 0.0), propellant=propellant, discrete_dampers=dampers
    )


def write(damping: Damping) -> dict:
    out = {"vehicle_ratio": damping.vehicle_ratio, "discrete_dampers": damping.discrete_dampers}
    p = damping.propellant
    out["propellant"] = p.kind
    if isinstance(p, ModalRatio):
        out["propellant_ratio"] = p.ratio
    elif isinstance(p, KelvinVoigt):
        out["propellant_viscosity"] = si(p.viscosity, "Pa*s")
    elif isinstance(p, Coefficients):
        out["propellant_coefficients"] = [si(k, "N*s/m^2") for k in p.coefficients]
    return out
