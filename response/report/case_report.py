"""What a case file says, parsed, with units and what follows from it (``lvtorsion case``)."""

from __future__ import annotations

import json
import math

from modal_model import Case
from modal_model.case.chug import CHUG_UNITS
from modal_model.errors import require


def case_summary(case: Case) -> dict:
    """The parsed case in SI with units in the keys, and the derived quantities a user checks first: the
    propellant's mass and polar inertia, the vehicle's roll inertia J without and with the propellant (what
    a host integrating the rigid roll divides by), the slices' shares.

    Parameters
    ----------
    case : Case

    Returns
    -------
    dict
        What ``lvtorsion case --json`` prints.
    """
    require(case, Case, "case", "a Case (load_case)")
    c = case.propellant
    out: dict = {
        "case": case.name,
        "title": case.title,
        "source": case.source,
        "propellant": {
            "outer_radius_m": c.outer_radius,
            "inner_radius_m": c.inner_radius,
            "length_m": c.length,
            "density_kg_m3": c.density,
            "shear_modulus_pa": c.shear_modulus,
            "temperature_k": case.temperature,
            "mass_kg": c.mass,
            "polar_inertia_kg_m2": c.polar_inertia,
            "inner_radius_from": "the bore's smallest radius"
            if case.sections["propellant"].inner_from_bore
            else "the file",
        },
        "laws": {name: law.describe() for name, law in case.laws().items()},
    }
    system = case.system
    if system is not None:  # the grain as modelled: its bore's, where [coupling] gives one
        mass, polar, what = system.grain_inertia()
        out["propellant"] |= {"mass_kg": mass, "polar_inertia_kg_m2": polar, "inertia_of": what}
    vehicle = case.vehicle
    if vehicle is not None:
        out["vehicle"] = {
            "stations": [
                {"name": s.name, "x_m": s.position, "inertia_kg_m2": s.inertia} for s in vehicle.stations
            ],
            "springs": len(vehicle.springs),
            "dampers": len(vehicle.dampers),
            "roll_inertia_without_propellant_kg_m2": vehicle.total_inertia,
            "roll_inertia_with_propellant_kg_m2": vehicle.total_inertia
            + out["propellant"]["polar_inertia_kg_m2"],
            "input_station": None if case.signals is None else case.signals.input_station,
        }
        deck = case.sections["vehicle"].deck
        if deck is not None:
            stick = deck.read()
            out["vehicle"]["deck"] = {
                "bdf": deck.path,
                "axis": deck.axis,
                "length_unit": deck.length_unit,
                "mass_unit": deck.mass_unit,
                "cards": stick.cards,
                "ignored": stick.ignored,
                "merged": stick.merged,
                "condensed": list(stick.condensed),
                "summary": stick.summary(),
            }
    if system is not None:
        out["coupling"] = {
            "model": system.coupling_model,
            "basis": case.basis,
            "attachment_radius": system.attachment_radius,
            "attachments": [{"station": a.station, "share": a.share} for a in system.attachments],
        }
    if case.signals is not None:
        out["signals"] = {
            "inputs": case.signals.inputs,
            "output_ports": {p.name: [p.quantity, *p.stations] for p in case.signals.output_ports},
        }
    out["damping"] = case.damping.describe() | {"text": case.damping.text()}
    out["reduction"] = case.reduction.describe()
    out["chug"] = {_with_unit(k): v for k, v in case.chug.items()}
    return out


#: The JSON key suffix of each [chug] value's SI unit.
_SUFFIX = {"Hz": "_hz", "N*m": "_n_m", "s": "_s", "": ""}


def _with_unit(key: str) -> str:
    return key + _SUFFIX[CHUG_UNITS[key]]


def _chug_text(chug: dict) -> str:
    """The [chug] values with their units (a frequency in Hz and rad/s)."""
    parts = []
    for key, unit in CHUG_UNITS.items():
        value = chug.get(_with_unit(key))
        if value is None:
            continue
        shown = {"N*m": "N·m"}.get(unit, unit)
        text = f"{key.replace('_', ' ')} {value:g}" + (f" {shown}" if shown else "")
        if unit == "Hz":
            text += f" ({2 * math.pi * value:.4g} rad/s)"
        parts.append(text)
    return ", ".join(parts)


def to_json(data: dict) -> str:
    return json.dumps(data, indent=2)


def to_text(data: dict) -> str:
    p = data["propellant"]
    temperature = "" if p["temperature_k"] is None else f", temperature {p['temperature_k'] - 273.15:.1f} °C"
    lines = [
        f"Case {data['case']}: {data['title']} ({data['source']})",
        "",
        "propellant: R0 = {:.5g} m, Ri = {:.5g} m, l = {:.5g} m, δ = {:.5g} kg/m³, G0 = {:.5g} Pa{}".format(
            p["outer_radius_m"],
            p["inner_radius_m"],
            p["length_m"],
            p["density_kg_m3"],
            p["shear_modulus_pa"],
            temperature,
        ),
        f"  mass {p['mass_kg']:.5g} kg, polar inertia {p['polar_inertia_kg_m2']:.5g} kg·m² (of "
        f"{p.get('inertia_of', 'the [propellant] cylinder')}; Ri from {p['inner_radius_from']})",
        "  laws: " + ", ".join(data["laws"]),
    ]
    v = data.get("vehicle")
    if v is not None:
        lines += [
            "",
            f"vehicle: {len(v['stations'])} stations, {v['springs']} springs, {v['dampers']} dampers; "
            + (
                f"input at station {v['input_station']}"
                if v["input_station"] is not None
                else "no input station (no state space, FMU or comparison)"
            ),
            f"  roll inertia J: {v['roll_inertia_without_propellant_kg_m2']:.6g} kg·m² without the "
            "propellant, "
            f"{v['roll_inertia_with_propellant_kg_m2']:.6g} kg·m² with it (the rigid roll's 1/(J s²))",
        ]
        if "deck" in v:
            d = v["deck"]
            lines.append(
                f"  read from {d['bdf']} (lengths in {d['length_unit']}, masses in {d['mass_unit']})"
            )
            lines += [f"  {line}" for line in d["summary"]]
        lines.append(f"  {'station':>10} {'x [m]':>10} {'inertia [kg·m²]':>16}")
        lines += [f"  {s['name']:>10} {s['x_m']:>10.4g} {s['inertia_kg_m2']:>16.6g}" for s in v["stations"]]
    c = data.get("coupling")
    if c is not None:
        shares = ", ".join(f"{a['station']} ({a['share']:.3f})" for a in c["attachments"])
        lines += [
            "",
            f"coupling: {c['model']}, basis {c['basis']}, bonded at the {c['attachment_radius']} radius to "
            f"stations (share of the propellant) {shares}",
        ]
    if "signals" in data:
        s = data["signals"]
        lines.append(
            "signals: inputs "
            + ", ".join(f"{k} at {v}" for k, v in s["inputs"].items())
            + ("; output ports " + ", ".join(s["output_ports"]) if s["output_ports"] else "")
        )
    lines += [
        "damping: " + data["damping"]["text"],
        "reduction: " + ", ".join(f"{k} {v}" for k, v in data["reduction"].items()),
    ]
    if data["chug"]:
        lines.append("chug: " + _chug_text(data["chug"]))
    return "\n".join(lines)
