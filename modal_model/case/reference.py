"""docs/CASE_FILE.md, made from the parser's own key tables (:func:`modal_model.case.tables`), so the
reference and the parser cannot drift apart (``scripts/case_file_reference.py`` writes it; a test checks
it is current)."""

from __future__ import annotations

from pathlib import Path

from .keys import Table

INTRO = """# Case-file reference

A case file is TOML. Every dimensional value is a **string with units**, read with
[pint](https://pint.readthedocs.io) (`"14.85 in"`, `"200 psi"`, `"2e5 N*m/rad"`, `"25 degC"`); a bare
number is refused where a unit is expected, and any unit of the right dimension is accepted. Plain numbers
(exponents, ratios, counts) are TOML numbers. Unknown keys are refused with a suggestion for a likely typo.

`lvtorsion case FILE` prints the parsed case with units and what follows from it (the propellant's mass
and polar inertia, the vehicle's roll inertia J with and without the propellant, the stations).
A minimal case of your own, three stations and one slice:
[`examples/minimal_vehicle.toml`](../examples/minimal_vehicle.toml) (tested:
`lvtorsion compare examples/minimal_vehicle.toml` runs). The built-in cases, {builtin}, are in
`modal_model/case/builtin/` (`lvtorsion case atlas-fire`).

This file is generated from the parser's key tables by `scripts/case_file_reference.py`; a test fails
when the two differ.
"""

INTRO_END = """
## Units

A quantity's column gives its dimension as an SI unit; the value may be written in any unit of that
dimension. Temperatures take `degC`, `degF` or `K`. Inertias in `lb*in^2` are pound-mass (the report's
convention), forces in `lbf`.

**Frequencies are read by kind**, not by dimension alone (pint takes the radian as dimensionless, so to it
rad/s and Hz are one dimension): a cyclic unit (`Hz`, `kHz`) is cycles per second; an angular one (`rad/s`,
`deg/s`, `rpm`, `rps`, `cycle/s`) is converted with ω = 2π f, so `"251.3 rad/s"` and `"2400 rpm"` are both
40 Hz. A bare inverse time (`"40 1/s"`, `"40/s"`) says neither and is refused, as is a unit that mixes the
two (`rad*Hz`). The same holds on the command line, in `--vary` distributions and in CSV headers.
"""


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ") if text else ""


def table_markdown(table: Table) -> str:
    """One table's section: its path, what it is, and a row per key."""
    title = f"`[{table.path}]`" if table.path else "Top level"
    lines = [
        f"## {title}",
        "",
        table.meaning,
        "",
        "| key | meaning | kind | unit (dimension) | required | default | allowed |",
        "|---|---|---|---|---|---|---|",
    ]
    for key in table.keys:
        unit = f"`{key.unit}`" if key.unit else ""
        lines.append(
            f"| `{key.name}` | {_cell(key.meaning)} | {key.kind} | {unit} | {'yes' if key.required else ''} "
            f"| {_cell(key.default)} | {_cell(key.allowed)} |"
        )
    return "\n".join(lines) + "\n"


def reference_markdown(tables: tuple[Table, ...], builtin: list[str]) -> str:
    """The whole reference (docs/CASE_FILE.md): `tables` in order, `builtin` the built-in case names."""
    intro = INTRO.format(builtin=", ".join(f"`{name}`" for name in builtin))
    return "\n".join([intro, *(table_markdown(t) for t in tables), INTRO_END.lstrip("\n")])


def write_reference(tables: tuple[Table, ...], builtin: list[str], path: Path) -> None:
    path.write_text(reference_markdown(tables, builtin), encoding="utf-8")
