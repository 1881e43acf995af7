"""Case files: TOML with every dimensional value a string with units, parsed with pint at this edge.

A case is a built-in name (package data in ``modal_model/cases``) or a path. Each section is checked for
missing and unknown keys (typos are caught with a suggestion); all values come out in SI.
"""

from __future__ import annotations

import difflib
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import InputError
from .propellant import HollowCylinder
from .units import parse_quantity, require_finite
from .viscoelastic import ViscoelasticModulus

#: Top-level keys a case file may hold (later layers read their own sections from ``Case.document``).
TOP_LEVEL_KEYS = frozenset({"title", "description", "propellant"})


def builtin_cases() -> list[str]:
    """Names of the cases that ship with the package."""
    folder = resources.files(__package__) / "cases"
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))


@dataclass(frozen=True, eq=False)
class Case:
    """A parsed case file.

    Attributes
    ----------
    name : str
        The built-in name, or the file stem for a path.
    title : str
        Free text from the file (``title``), or the name.
    source : str
        Where the case came from (path or ``builtin:NAME``).
    propellant : HollowCylinder
        The ``[propellant]`` section.
    viscoelastic : ViscoelasticModulus or None
        The ``[propellant.viscoelastic]`` section, if present.
    document : dict
        The raw TOML document, for sections read by other layers.
    """

    name: str
    title: str
    source: str
    propellant: HollowCylinder
    viscoelastic: ViscoelasticModulus | None
    document: dict[str, Any] = field(repr=False)


def check_keys(table: object, where: str, required: set[str], optional: set[str] = frozenset()) -> dict:
    """Check a TOML table for missing and unknown keys; return it.

    Raises
    ------
    InputError
        Naming the first missing or unknown key, with a suggestion for likely typos.
    """
    if not isinstance(table, dict):
        raise InputError(where, f"must be a table ([{where}]); got {type(table).__name__}")
    allowed = required | optional
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise InputError(
                f"{where}.{key}" if where else key,
                f"unknown key{hint} (allowed: {', '.join(sorted(allowed))})",
            )
    for key in sorted(required):
        if key not in table:
            raise InputError(f"{where}.{key}" if where else key, "missing (required)")
    return table


def read_document(case: str | Path) -> tuple[str, str, dict[str, Any]]:
    """Locate and parse a case: returns (name, source, TOML document)."""
    text = str(case)
    if text in builtin_cases():
        resource = resources.files(__package__) / "cases" / f"{text}.toml"
        name, source, raw = text, f"builtin:{text}", resource.read_bytes()
    else:
        path = Path(text)
        if not path.is_file():
            raise InputError(
                "case", f"no built-in case or file named {text!r} (built-in: {', '.join(builtin_cases())})"
            )
        try:
            raw = path.read_bytes()
        except OSError as exc:
            raise InputError("case", f"cannot read {text!r}: {exc.strerror}") from None
        name, source = path.stem, str(path)
    try:
        document = tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError("case", f"{source} is not valid TOML: {exc}") from None
    return name, source, document


def _propellant(table: object) -> tuple[HollowCylinder, ViscoelasticModulus | None]:
    keys = {"outer_radius", "inner_radius", "length", "density", "shear_modulus"}
    table = check_keys(table, "propellant", keys, {"viscoelastic"})
    units = {
        "outer_radius": "m",
        "inner_radius": "m",
        "length": "m",
        "density": "kg/m**3",
        "shear_modulus": "Pa",
    }
    values = {k: parse_quantity(table[k], units[k], f"propellant.{k}") for k in keys}
    if values["inner_radius"] >= values["outer_radius"]:
        raise InputError(
            "propellant.inner_radius",
            f"must be smaller than outer_radius ({table['inner_radius']} >= {table['outer_radius']})",
        )
    cylinder = HollowCylinder(**values)
    if "viscoelastic" not in table:
        return cylinder, None
    where = "propellant.viscoelastic"
    visco = check_keys(
        table["viscoelastic"],
        where,
        {"storage_coefficient", "storage_exponent"},
        {"loss_coefficient", "loss_exponent"},
    )
    kappa = require_finite(
        visco["storage_exponent"], f"{where}.storage_exponent", positive=False, minimum=0.0
    )
    epsilon = require_finite(
        visco.get("loss_exponent", 0.0), f"{where}.loss_exponent", positive=False, minimum=0.0
    )
    k1 = parse_quantity(visco["storage_coefficient"], f"Pa*s**{kappa}", f"{where}.storage_coefficient")
    k2 = (
        parse_quantity(
            visco["loss_coefficient"], f"Pa*s**{epsilon}", f"{where}.loss_coefficient", positive=False
        )
        if "loss_coefficient" in visco
        else 0.0
    )
    if k2 < 0.0:
        raise InputError(f"{where}.loss_coefficient", f"must be >= 0; got {visco['loss_coefficient']!r}")
    return cylinder, ViscoelasticModulus(k1, kappa, k2, epsilon)


def load_case(case: str | Path, *, extra_sections: frozenset[str] = frozenset()) -> Case:
    """Load a built-in case by name, or a case file by path.

    Parameters
    ----------
    case : str or Path
        Built-in name (see :func:`builtin_cases`) or path to a TOML file.
    extra_sections : frozenset of str
        Top-level sections read by other layers, accepted here without being parsed.

    Returns
    -------
    Case

    Raises
    ------
    InputError
        For a missing file, invalid TOML, missing or unknown keys, values without units, wrong
        dimensions, NaN or non-positive values, Ri >= R0.
    """
    name, source, document = read_document(case)
    check_keys(document, "", {"propellant"}, (TOP_LEVEL_KEYS | extra_sections) - {"propellant"})
    title = document.get("title", name)
    if not isinstance(title, str):
        raise InputError("title", f"must be a string; got {title!r}")
    cylinder, visco = _propellant(document["propellant"])
    return Case(name, title, source, cylinder, visco, document)
