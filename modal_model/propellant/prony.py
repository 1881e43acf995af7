"""A causal viscoelastic propellant: the Prony series (generalized Maxwell) shear relaxation modulus.

    G(t) = G∞ + Σ g_i exp(−t / τ_i),        G*(ω) = G∞ + Σ g_i iωτ_i / (1 + iωτ_i)

Causal by construction (a sum of relaxing springs-and-dashpots), passive for g_i >= 0, relaxed at ω → 0
(G∞) and glassy at ω → ∞ (G∞ + Σ g_i). The terms come from the case file, explicitly, or fitted with
non-negative least squares on log-spaced relaxation times (``scipy.optimize.lsq_linear`` with bounds: the
fit is linear in G∞ and g_i once the τ_i are fixed, so a bounded linear least-squares solve is exact and
needs no further dependency; pyvisco does the same on the same kind of grid) to

* the report's storage law G0 + K1 ω^κ (and a loss law K2 ω^ε where one is given), over a chosen band, or
* a measured master curve (frequency, storage, loss) with a WLF temperature shift
  log10 a_T = −C1 (T − T_ref) / (C2 + T − T_ref), τ_i(T) = a_T τ_i(T_ref).

The report (eqs 2-37, 2-38) gives a storage modulus rising like ω and calls the loss small; a causal material
cannot have both (Kramers–Kronig): :func:`fit_prony` on the storage law alone tells what loss it implies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..errors import InputError
from ..units import require_finite


@dataclass(frozen=True)
class PronySeries:
    """G∞ and the Maxwell terms (g_i, τ_i), SI, at the reference temperature.

    Parameters
    ----------
    long_term_modulus : float
        G∞ [Pa] >= 0 (relaxed).
    moduli : tuple of float
        g_i [Pa] >= 0.
    times : tuple of float
        τ_i [s] > 0.
    """

    long_term_modulus: float
    moduli: tuple[float, ...]
    times: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "moduli", tuple(float(g) for g in self.moduli))
        object.__setattr__(self, "times", tuple(float(t) for t in self.times))
        require_finite(self.long_term_modulus, "prony.long_term_modulus", positive=False, minimum=0.0)
        if not self.moduli:
            raise InputError("prony.terms", "at least one term {modulus, time} is required")
        if len(self.moduli) != len(self.times):
            raise InputError("prony.terms", "every term needs a modulus and a time")
        for k, (g, tau) in enumerate(zip(self.moduli, self.times, strict=True)):
            require_finite(g, f"prony.terms[{k}].modulus", positive=False, minimum=0.0)
            require_finite(tau, f"prony.terms[{k}].time")
        if self.glassy_modulus <= 0.0:
            raise InputError("prony", "the moduli add up to zero: the material has no stiffness")

    @property
    def n_terms(self) -> int:
        return len(self.moduli)

    @property
    def glassy_modulus(self) -> float:
        """G∞ + Σ g_i [Pa], the instantaneous modulus."""
        return self.long_term_modulus + sum(self.moduli)

    def complex_modulus(self, omega: np.ndarray | float) -> np.ndarray:
        """G*(ω) = G∞ + Σ g_i iωτ_i / (1 + iωτ_i) [Pa], ω in rad/s."""
        w = np.asarray(omega, dtype=float)[..., None]
        wt = 1j * w * np.array(self.times)
        return self.long_term_modulus + (np.array(self.moduli) * wt / (1.0 + wt)).sum(axis=-1)

    def relaxation(self, t: np.ndarray | float) -> np.ndarray:
        """G(t) [Pa]."""
        t = np.asarray(t, dtype=float)[..., None]
        return self.long_term_modulus + (np.array(self.moduli) * np.exp(-t / np.array(self.times))).sum(
            axis=-1
        )

    def shifted(self, shift: float) -> PronySeries:
        """The same material at another temperature: every τ_i multiplied by the shift factor a_T."""
        require_finite(shift, "temperature shift factor")
        return PronySeries(self.long_term_modulus, self.moduli, tuple(t * shift for t in self.times))


@dataclass(frozen=True)
class WLF:
    """Williams–Landel–Ferry time–temperature shift, log10 a_T = −C1 (T − T_ref) / (C2 + T − T_ref).

    Parameters
    ----------
    c1 : float
        C1 (dimensionless).
    c2 : float
        C2 [K].
    reference_temperature : float
        T_ref [K], the temperature of the master curve or the explicit terms.
    valid_range : tuple of float
        (T_low, T_high) [K], the temperatures the data cover; others are refused.
    """

    c1: float
    c2: float
    reference_temperature: float
    valid_range: tuple[float, float]

    def __post_init__(self) -> None:
        require_finite(self.c1, "wlf.c1")
        require_finite(self.c2, "wlf.c2")
        require_finite(self.reference_temperature, "wlf.reference_temperature")
        low, high = self.valid_range
        if not (0.0 < low < high and math.isfinite(high)):
            raise InputError("wlf.valid_range", f"needs 0 K < low < high; got {self.valid_range!r}")
        if self.c2 + low - self.reference_temperature <= 0.0:
            raise InputError("wlf.valid_range", "C2 + T − T_ref must stay > 0 over the range (WLF diverges)")

    def shift(self, temperature: float) -> float:
        """a_T at `temperature` [K]; outside `valid_range` an :class:`InputError`."""
        low, high = self.valid_range
        if not low <= temperature <= high:
            raise InputError(
                "temperature",
                f"{temperature - 273.15:.1f} degC lies outside the WLF data range "
                f"{low - 273.15:.1f} to {high - 273.15:.1f} degC",
            )
        dt = temperature - self.reference_temperature
        return 10.0 ** (-self.c1 * dt / (self.c2 + dt))


@dataclass(frozen=True, eq=False)
class PronyFit:
    """A fitted series and how well it fits (result object).

    Attributes
    ----------
    series : PronySeries
    band_hz : tuple of float
        The fitted band [Hz].
    frequency_hz : numpy.ndarray
        Fit points [Hz].
    storage, loss : numpy.ndarray
        The target G′ [Pa] and, if given, G″ [Pa] (None: the fit knew storage only).
    storage_error, loss_error : float
        max |fit / target − 1| over the band (loss_error None without loss data).
    source : str
        What was fitted ("storage law", a file name).
    """

    series: PronySeries
    band_hz: tuple[float, float]
    frequency_hz: np.ndarray
    storage: np.ndarray
    loss: np.ndarray | None
    storage_error: float
    loss_error: float | None
    source: str

    @property
    def loss_factor(self) -> np.ndarray:
        """tan δ = G″ / G′ of the fitted series over the band."""
        g = self.series.complex_modulus(2.0 * np.pi * self.frequency_hz)
        return g.imag / g.real


def check_band(band_hz: tuple[float, float], field: str = "prony.band") -> tuple[float, float]:
    """Return a band (low, high) [Hz] with 0 < low < high, else :class:`InputError`."""
    low, high = (float(x) for x in band_hz)
    if not (math.isfinite(low) and math.isfinite(high) and 0.0 < low < high):
        raise InputError(field, f"needs 0 Hz < low < high; got {low:g} Hz, {high:g} Hz")
    return low, high


def fit_prony(
    frequency_hz: np.ndarray,
    storage: np.ndarray,
    loss: np.ndarray | None = None,
    *,
    band_hz: tuple[float, float] | None = None,
    terms_per_decade: float = 2.0,
    extension_decades: float = 0.5,
    source: str = "data",
) -> PronyFit:
    """Fit G∞ >= 0 and g_i >= 0 on log-spaced τ_i to storage (and loss) data by bounded least squares.

    Long because the data's checks, the relaxation times' grid and the bounded least squares with its error
    report are one fit.

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        Increasing frequencies [Hz] of the data.
    storage, loss : numpy.ndarray
        G′ and G″ [Pa] at those frequencies (loss optional: without it only G′ is fitted and G″ follows).
    band_hz : tuple of float, optional
        Fit only the data in this band (default: all of it).
    terms_per_decade : float
        Relaxation times per decade (default 2: a smooth spectrum; more only chases noise).
    extension_decades : float
        The τ_i span 1/ω over the band extended by this much at each end (default half a decade).
    source : str
        A label for reports.

    Returns
    -------
    PronyFit
        Residuals are relative (each point weighs by 1/|target|), so every decade counts alike.
    """
    f = np.asarray(frequency_hz, dtype=float)
    storage = np.asarray(storage, dtype=float)
    if f.ndim != 1 or f.size < 3 or storage.shape != f.shape:
        raise InputError("prony.data", "needs at least three frequencies with a storage modulus each")
    if np.any(~np.isfinite(f)) or np.any(np.diff(f) <= 0.0) or f[0] <= 0.0:
        raise InputError("prony.data", "frequencies must be finite, > 0 and strictly increasing")
    if np.any(~np.isfinite(storage)) or np.any(storage <= 0.0):
        raise InputError("prony.data", "storage moduli must be finite and > 0")
    if loss is not None:
        loss = np.asarray(loss, dtype=float)
        if loss.shape != f.shape or np.any(~np.isfinite(loss)) or np.any(loss < 0.0):
            raise InputError("prony.data", "loss moduli must be finite and >= 0, one per frequency")
    low, high = check_band(band_hz if band_hz is not None else (f[0], f[-1]))
    inside = (f >= low * (1 - 1e-12)) & (f <= high * (1 + 1e-12))
    if inside.sum() < 3:
        raise InputError("prony.band", f"fewer than three data points lie in {low:g} to {high:g} Hz")
    f, storage = f[inside], storage[inside]
    loss = None if loss is None else loss[inside]
    if not terms_per_decade > 0.0:
        raise InputError("prony.terms_per_decade", f"must be > 0; got {terms_per_decade!r}")
    w = 2.0 * np.pi * f
    decades = math.log10(high / low) + 2.0 * extension_decades
    tau = np.geomspace(
        1.0 / (2 * np.pi * high * 10**extension_decades),
        1.0 / (2 * np.pi * low / 10**extension_decades),
        max(2, round(terms_per_decade * decades) + 1),
    )
    wt = w[:, None] * tau[None, :]
    storage_rows = np.hstack([np.ones((w.size, 1)), wt**2 / (1.0 + wt**2)])
    rows, target = [storage_rows / storage[:, None]], [np.ones(w.size)]
    if loss is not None:
        weight = np.maximum(loss, 1e-3 * storage)  # relative to the loss, floored where it is tiny
        rows.append(np.hstack([np.zeros((w.size, 1)), wt / (1.0 + wt**2)]) / weight[:, None])
        target.append(loss / weight)
    solution = optimize.lsq_linear(np.vstack(rows), np.concatenate(target), bounds=(0.0, np.inf))
    x = solution.x
    keep = x[1:] > 1e-12 * x.sum()  # terms the fit did not use carry nothing
    series = PronySeries(float(x[0]), tuple(x[1:][keep]), tuple(tau[keep]))
    g = series.complex_modulus(w)
    loss_error = (
        None if loss is None else float(np.max(np.abs(g.imag - loss) / np.maximum(loss, 1e-3 * storage)))
    )
    return PronyFit(
        series,
        (low, high),
        f,
        storage,
        loss,
        float(np.max(np.abs(g.real / storage - 1.0))),
        loss_error,
        source,
    )


@dataclass(frozen=True, eq=False)
class PronyMaterial:
    """The propellant's Prony series as the case gives it (result object).

    Attributes
    ----------
    reference : PronySeries
        The terms at the reference temperature (the WLF T_ref, or the only temperature there is).
    fit : PronyFit or None
        How the terms were fitted, if they were.
    wlf : WLF or None
        The time–temperature shift, if the case gives one.
    temperature : float or None
        The case's temperature [K] (``[propellant] temperature``; needs `wlf` to matter).
    """

    reference: PronySeries
    fit: PronyFit | None = None
    wlf: WLF | None = None
    temperature: float | None = None

    def at(self, temperature: float | None = None) -> PronySeries:
        """The series at `temperature` [K] (default: the case's), shifted by WLF."""
        temperature = self.temperature if temperature is None else temperature
        if temperature is None or self.wlf is None:
            if temperature is not None and self.wlf is None and temperature != self.temperature:
                raise InputError(
                    "temperature", "the case has no [propellant.prony.wlf] shift for other temperatures"
                )
            return self.reference
        return self.reference.shifted(self.wlf.shift(temperature))


def storage_law_data(
    shear_modulus: float, storage, loss, band_hz: tuple[float, float], points: int = 200
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """The report's law on a log grid over the band: f [Hz], G0 + G1(ω) [Pa] and G2(ω) [Pa] (None if no loss).

    `storage` and `loss` are ω [rad/s] -> Pa callables (eqs 2-37, 2-38); `loss` None when the case has none.
    """
    low, high = check_band(band_hz)
    f = np.geomspace(low, high, points)
    w = 2.0 * np.pi * f
    return f, shear_modulus + storage(w), None if loss is None else loss(w)


def read_master_curve(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A measured master curve: CSV with header ``frequency [Hz], storage [MPa], loss [MPa]`` (any units).

    Returns frequency [Hz], storage and loss moduli [Pa]. Refuses what :func:`modal_model.units.read_table`
    refuses, and frequencies that do not increase strictly (naming the line).
    """
    from pathlib import Path

    from ..units import read_table

    f, storage, loss = read_table(
        path, ("Hz", "Pa", "Pa"), "prony.master_curve", "frequency [Hz], storage [Pa], loss [Pa]"
    ).T
    if np.any(np.diff(f) <= 0.0):
        bad = int(np.flatnonzero(np.diff(f) <= 0.0)[0]) + 3
        raise InputError(
            "prony.master_curve", f"{Path(path).name}: frequency must increase strictly (line {bad})"
        )
    return f, storage, loss
