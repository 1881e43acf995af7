"""``[propellant]``: the cylinder, its temperature, and the material laws beyond G0 (``viscoelastic``,
``prony`` with its ``wlf`` shift)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..propellant.laws import Materials
from ..propellant.prony import (
    WLF,
    PronyMaterial,
    PronySeries,
    check_band,
    fit_prony,
    read_master_curve,
    storage_law_data,
)
from ..propellant.shear_modes import HollowCylinder
from ..propellant.viscoelastic import ViscoelasticModulus
from ..units import parse_quantity, parse_temperature, require_finite
from .keys import Key, Table, pair, quantity, si

PROPELLANT = Table(
    "propellant",
    "The propellant grain: a hollow cylinder of R0, Ri and length l, bonded to the case at R0.",
    (
        Key("outer_radius", "R0, the case-bonded radius", "m", required=True),
        Key(
            "inner_radius",
            "Ri, the bore (below R0); where [coupling] gives the bore (a profile, a solid's section) it "
            "may be left out, and must lie within the radii that bore spans",
            "m",
            default="required, unless [coupling] gives the bore: then its smallest radius",
        ),
        Key("length", "l, the grain's length", "m", required=True),
        Key("density", "mass density δ", "kg/m**3", required=True),
        Key("shear_modulus", "G0, the elastic (zero-frequency) shear modulus", "Pa", required=True),
        Key(
            "temperature",
            "the propellant's temperature; shifts the Prony terms by the WLF constants",
            "K",
            kind="temperature",
            default="the Prony terms' own temperature",
        ),
        Key("viscoelastic", "the report's storage and loss power laws", kind="table"),
        Key("prony", "the causal material, a Prony series", kind="table"),
    ),
)
VISCOELASTIC = Table(
    "propellant.viscoelastic",
    "The report's quasi-elastic law (eqs 2-37..2-39): G1 = K1 ω^κ, G2 = K2 ω^ε, ω in rad/s.",
    (
        Key("storage_coefficient", "K1", "Pa*s**κ", required=True),
        Key("storage_exponent", "κ", kind="number", required=True, allowed=">= 0"),
        Key("loss_coefficient", "K2 (for the loss-modulus damping)", "Pa*s**ε", default="0"),
        Key("loss_exponent", "ε", kind="number", default="0", allowed=">= 0"),
    ),
)
PRONY_SOURCES = ("terms", "fit", "master_curve")
PRONY = Table(
    "propellant.prony",
    "The Prony series G(t) = G∞ + Σ g_i exp(−t/τ_i): explicit terms, a fit to the storage law, or a fit "
    "to a measured master curve (exactly one of terms, fit, master_curve).",
    (
        Key("long_term_modulus", "G∞, with terms", "Pa"),
        Key("terms", "[{ modulus = g_i, time = τ_i }, ...]", kind="array of tables"),
        Key(
            "fit", "fit the storage law of [propellant.viscoelastic]", kind="string", allowed='"storage-law"'
        ),
        Key("master_curve", "a CSV file: frequency [Hz], storage [Pa], loss [Pa] (any units)", kind="string"),
        Key(
            "band",
            "the fitted band [low, high]",
            "Hz",
            kind="array",
            default="the data's span (required with fit)",
        ),
        Key("terms_per_decade", "relaxation times per decade of the fit", kind="number", default="2"),
        Key("wlf", "the time-temperature shift", kind="table"),
    ),
)
PRONY_TERM = Table(
    "propellant.prony.terms[]",
    "One Prony term.",
    (Key("modulus", "g_i >= 0", "Pa", required=True), Key("time", "τ_i", "s", required=True)),
)
WLF_TABLE = Table(
    "propellant.prony.wlf",
    "Williams-Landel-Ferry shift, log10 a_T = −C1 (T − T_ref) / (C2 + T − T_ref).",
    (
        Key("c1", "C1", kind="number", required=True),
        Key("c2", "C2", "K", required=True),
        Key(
            "reference_temperature",
            "T_ref, of the terms or master curve",
            "K",
            kind="temperature",
            required=True,
        ),
        Key("valid_range", "[low, high]: the temperatures the data cover", "K", kind="array", required=True),
    ),
)
TABLES = (PROPELLANT, VISCOELASTIC, PRONY, PRONY_TERM, WLF_TABLE)


@dataclass(frozen=True, kw_only=True)
class PronySpec:
    """Where the Prony terms come from (what the file says) and the material it gives."""

    source: str
    long_term_modulus: float | None = None
    terms: tuple[tuple[float, float], ...] = ()
    band: tuple[float, float] | None = None
    terms_per_decade: float | None = None
    master_curve: str | None = None
    wlf: WLF | None = None
    material: PronyMaterial = field(compare=False, repr=False)


@dataclass(frozen=True, kw_only=True)
class PropellantSection:
    """The parsed ``[propellant]`` (SI)."""

    cylinder: HollowCylinder
    temperature: float | None = None
    viscoelastic: ViscoelasticModulus | None = None
    prony: PronySpec | None = None
    inner_from_bore: bool = False  # the file left inner_radius out: the cylinder's is the bore's smallest

    @property
    def materials(self) -> Materials:
        material = None if self.prony is None else self.prony.material
        if material is not None and self.temperature is not None:
            material = PronyMaterial(material.reference, material.fit, material.wlf, self.temperature)
        return Materials(self.viscoelastic, material, self.temperature)


def _viscoelastic(table: object) -> ViscoelasticModulus:
    where = VISCOELASTIC.path
    visco = VISCOELASTIC.check(table)
    kappa = require_finite(
        visco["storage_exponent"], f"{where}.storage_exponent", positive=False, minimum=0.0
    )
    epsilon = require_finite(
        visco.get("loss_exponent", 0.0), f"{where}.loss_exponent", positive=False, minimum=0.0
    )
    k1 = parse_quantity(visco["storage_coefficient"], f"Pa*s**{kappa}", f"{where}.storage_coefficient")
    k2 = 0.0
    if "loss_coefficient" in visco:
        k2 = parse_quantity(
            visco["loss_coefficient"], f"Pa*s**{epsilon}", f"{where}.loss_coefficient", positive=False
        )
        if k2 < 0.0:
            raise InputError(f"{where}.loss_coefficient", f"must be >= 0; got {visco['loss_coefficient']!r}")
    return ViscoelasticModulus(k1, kappa, k2, epsilon)


def _wlf(table: object) -> WLF:
    where = WLF_TABLE.path
    table = WLF_TABLE.check(table)
    span = pair(table["valid_range"], f"{where}.valid_range", '["-40 degC", "60 degC"]')
    return WLF(
        require_finite(table["c1"], f"{where}.c1"),
        parse_quantity(table["c2"], "K", f"{where}.c2"),
        parse_temperature(table["reference_temperature"], f"{where}.reference_temperature"),
        tuple(parse_temperature(t, f"{where}.valid_range") for t in span),
    )


def _prony(
    table: object,
    cylinder: HollowCylinder,
    visco: ViscoelasticModulus | None,
    folder: Path | None,
    temperature: float | None,
) -> PronySpec:
    """``[propellant.prony]``: explicit terms, a fit to the storage law, or to a measured master curve."""
    where = PRONY.path
    prony = PRONY.check(table)
    given = [k for k in PRONY_SOURCES if k in prony]
    if len(given) != 1:
        raise InputError(
            where, "give exactly one of terms (with long_term_modulus), fit = 'storage-law', master_curve"
        )
    band = None
    if "band" in prony:
        span = pair(prony["band"], f"{where}.band", '["1 Hz", "3000 Hz"]')
        band = check_band(tuple(parse_quantity(v, "Hz", f"{where}.band") for v in span), f"{where}.band")
    per_decade = require_finite(prony.get("terms_per_decade", 2.0), f"{where}.terms_per_decade")
    wlf = _wlf(prony["wlf"]) if "wlf" in prony else None
    spec = {"source": given[0], "band": band, "wlf": wlf}
    if "terms_per_decade" in prony:
        spec["terms_per_decade"] = per_decade
    fit = None
    if given == ["terms"]:
        if "long_term_modulus" not in prony:
            raise InputError(f"{where}.long_term_modulus", "missing (required with terms)")
        terms = prony["terms"]
        if not isinstance(terms, list) or not terms:
            raise InputError(f"{where}.terms", "must be a non-empty array of { modulus = ..., time = ... }")
        pairs = []
        for k, term in enumerate(terms):
            w = f"{where}.terms[{k}]"
            term = PRONY_TERM.check(term, w)
            modulus = parse_quantity(term["modulus"], "Pa", f"{w}.modulus", positive=False)
            if modulus < 0.0:
                raise InputError(f"{w}.modulus", f"must be >= 0; got {term['modulus']!r}")
            pairs.append((modulus, parse_quantity(term["time"], "s", f"{w}.time")))
        g_inf = parse_quantity(prony["long_term_modulus"], "Pa", f"{where}.long_term_modulus", positive=False)
        series = PronySeries(g_inf, tuple(g for g, _ in pairs), tuple(t for _, t in pairs))
        spec |= {"long_term_modulus": g_inf, "terms": tuple(pairs)}
    elif given == ["fit"]:
        if prony["fit"] != "storage-law":
            raise InputError(f"{where}.fit", f"only 'storage-law' can be fitted; got {prony['fit']!r}")
        if visco is None:
            raise InputError(f"{where}.fit", "fitting the storage law needs [propellant.viscoelastic]")
        if band is None:
            raise InputError(f"{where}.band", "missing (required with fit = 'storage-law')")
        loss = visco.loss if visco.loss_coefficient > 0.0 else None
        f, storage, loss_data = storage_law_data(cylinder.shear_modulus, visco.storage, loss, band)
        fit = fit_prony(
            f, storage, loss_data, terms_per_decade=per_decade, source="storage law (eqs 2-37, 2-38)"
        )
        series = fit.series
    else:
        name = prony["master_curve"]
        if not isinstance(name, str) or not name:
            raise InputError(f"{where}.master_curve", f"must be a file name; got {name!r}")
        path = (folder / name) if folder is not None and not Path(name).is_absolute() else Path(name)
        f, storage, loss_data = read_master_curve(path)
        fit = fit_prony(f, storage, loss_data, band_hz=band, terms_per_decade=per_decade, source=path.name)
        series = fit.series
        spec["master_curve"] = str(path)
    material = PronyMaterial(series, fit, wlf, temperature)
    material.at()  # refuses a temperature outside the WLF data range now, naming the field
    return PronySpec(**spec, material=material)


def envelope(table: object) -> tuple[float, float, float | None]:
    """R0, l and Ri [m] of ``[propellant]`` (Ri None where the file leaves it out): what [coupling] is read
    with, before the cylinder is whole."""
    table = PROPELLANT.check(table)
    where = PROPELLANT.path
    inner = quantity(table, "inner_radius", "m", where) if "inner_radius" in table else None
    return quantity(table, "outer_radius", "m", where), quantity(table, "length", "m", where), inner


def read(
    table: object, folder: Path | None, bore_span: tuple[float, float] | None = None
) -> PropellantSection:
    """``[propellant]`` and its sub-tables (`folder`: where relative file names are found; `bore_span`: the
    smallest and largest radius of the bore [coupling] gives, which the inner radius must lie within, and
    whose smallest is the inner radius where the file leaves it out)."""
    where = PROPELLANT.path
    table = PROPELLANT.check(table)
    units = {"outer_radius": "m", "length": "m", "density": "kg/m**3", "shear_modulus": "Pa"}
    values = {k: quantity(table, k, unit, where) for k, unit in units.items()}
    if "inner_radius" in table:
        values["inner_radius"] = quantity(table, "inner_radius", "m", where)
        if bore_span is not None and not (
            bore_span[0] * (1 - 1e-9) <= values["inner_radius"] <= bore_span[1] * (1 + 1e-9)
        ):
            raise InputError(
                f"{where}.inner_radius",
                f"{table['inner_radius']!r} contradicts the bore [coupling] gives ({bore_span[0]:.6g} to "
                f"{bore_span[1]:.6g} m): leave it out (the bore is the grain's geometry) or give a radius it "
                "spans",
            )
    elif bore_span is not None:
        values["inner_radius"] = bore_span[0]
    else:
        raise InputError(
            f"{where}.inner_radius",
            "missing (required unless [coupling] bore or [coupling.solid] gives the bore)",
        )
    if values["inner_radius"] >= values["outer_radius"]:
        raise InputError(
            f"{where}.inner_radius",
            f"must be smaller than outer_radius ({table['inner_radius']} >= {table['outer_radius']})",
        )
    cylinder = HollowCylinder(**{k: values[k] for k in ("outer_radius", "inner_radius", "length")},
                              density=values["density"], shear_modulus=values["shear_modulus"])  # fmt: skip
    temperature = (
        parse_temperature(table["temperature"], f"{where}.temperature") if "temperature" in table else None
    )
    visco = _viscoelastic(table["viscoelastic"]) if "viscoelastic" in table else None
    prony = _prony(table["prony"], cylinder, visco, folder, temperature) if "prony" in table else None
    return PropellantSection(
        cylinder=cylinder,
        temperature=temperature,
        viscoelastic=visco,
        prony=prony,
        inner_from_bore="inner_radius" not in table,
    )


def write(section: PropellantSection) -> dict:
    """The section as a case file's table (SI values with units)."""
    c = section.cylinder
    out = {
        "outer_radius": si(c.outer_radius, "m"),
        "length": si(c.length, "m"),
        "density": si(c.density, "kg/m^3"),
        "shear_modulus": si(c.shear_modulus, "Pa"),
    }
    if not section.inner_from_bore:
        out["inner_radius"] = si(c.inner_radius, "m")
    if section.temperature is not None:
        out["temperature"] = si(section.temperature, "K")
    v = section.viscoelastic
    if v is not None:
        out["viscoelastic"] = {
            "storage_coefficient": si(v.storage_coefficient, f"Pa*s^{v.storage_exponent!r}"),
            "storage_exponent": v.storage_exponent,
        }
        if v.loss_coefficient:
            out["viscoelastic"] |= {
                "loss_coefficient": si(v.loss_coefficient, f"Pa*s^{v.loss_exponent!r}"),
                "loss_exponent": v.loss_exponent,
            }
    p = section.prony
    if p is not None:
        prony: dict = {}
        if p.source == "terms":
            prony["long_term_modulus"] = si(p.long_term_modulus, "Pa")
            prony["terms"] = [{"modulus": si(g, "Pa"), "time": si(t, "s")} for g, t in p.terms]
        elif p.source == "fit":
            prony["fit"] = "storage-law"
        else:
            prony["master_curve"] = p.master_curve
        if p.band is not None:
            prony["band"] = [si(f, "Hz") for f in p.band]
        if p.terms_per_decade is not None:
            prony["terms_per_decade"] = p.terms_per_decade
        if p.wlf is not None:
            w = p.wlf
            prony["wlf"] = {
                "c1": w.c1,
                "c2": si(w.c2, "K"),
                "reference_temperature": si(w.reference_temperature, "K"),
                "valid_range": [si(t, "K") for t in w.valid_range],
            }
        out["prony"] = prony
    return out
