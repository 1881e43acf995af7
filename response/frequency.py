"""Frequency response of the torsion models per unit input torque (python-control)."""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from modal_model import InputError
from modal_model.coupled.poles import Pole, system_frequencies
from modal_model.statespace.model import TorsionStateSpace
from modal_model.units import quantity_in


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """One output per unit input torque, for several propellant assumptions (result object).

    Attributes
    ----------
    output, output_unit, input : str
        Signal names; the response unit is ``output_unit / (N·m)``.
    frequency_hz : numpy.ndarray
        Frequencies [Hz].
    response : dict
        Assumption -> complex response, same length as `frequency_hz`.
    system : dict
        Assumption -> its system frequencies (rigid roll excluded): undamped modes, or the damped poles of
        a law with its own loss (:func:`modal_model.coupled.poles.system_frequencies`).
    """

    output: str
    output_unit: str
    input: str
    frequency_hz: np.ndarray
    response: dict[str, np.ndarray]
    system: dict[str, list[Pole]]

    @property
    def unit(self) -> str:
        return f"{self.output_unit}/(N·m)"


def as_models(models: object) -> dict[str, TorsionStateSpace]:
    """Law -> model from a dict of models or one model (its law the key); InputError for anything else."""
    if isinstance(models, TorsionStateSpace):
        return {models.assumption: models}
    if not (
        isinstance(models, dict) and models and all(isinstance(m, TorsionStateSpace) for m in models.values())
    ):
        raise InputError("models", f"must be a model or a dict of them (case_models); got {models!r}")
    return models


def frequency_response(
    models: dict[str, TorsionStateSpace], output: str, frequency_hz: np.ndarray, input: str | None = None
) -> FrequencyResponse:
    """Evaluate ``output / input`` of each model at `frequency_hz` (`input`: default the first).

    Parameters
    ----------
    models : dict or TorsionStateSpace
        Law -> model (:func:`modal_model.case_models`; every model has the same signals), or one model.
    output : str
        An output name (``model.output_units`` lists them), e.g. ``"attach_accel"``.
    frequency_hz : numpy.ndarray
        [Hz] (:func:`frequency_range` takes units).
    input : str, optional
        An input name (default the first, the booster torque).

    Returns
    -------
    FrequencyResponse
    """
    models = as_models(models)
    first = next(iter(models.values()))
    names = list(first.output_units)
    if output not in names:
        raise InputError("output_signal", f"unknown output {output!r}; allowed: {', '.join(names)}")
    inputs = list(first.input_units)
    input = inputs[0] if input is None else input
    if input not in inputs:
        raise InputError("input_signal", f"unknown input {input!r}; allowed: {', '.join(inputs)}")
    wrong = f"must be numbers in Hz (frequency_range takes units); got {frequency_hz!r}"
    if isinstance(frequency_hz, bool | str | bytes):
        raise InputError("frequency", wrong)
    try:
        frequency_hz = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    except (TypeError, ValueError):
        raise InputError("frequency", wrong) from None
    if frequency_hz.ndim != 1:
        raise InputError("frequency", wrong)
    if frequency_hz.size == 0 or np.any(~np.isfinite(frequency_hz)) or np.any(frequency_hz <= 0.0):
        raise InputError("frequency", "frequencies must be finite and > 0 Hz")
    k = names.index(output)
    omega = 2.0 * np.pi * frequency_hz
    j = inputs.index(input)
    response = {name: output_response(m, k, omega, j) for name, m in models.items()}
    system = {name: system_frequencies(m) for name, m in models.items()}
    return FrequencyResponse(output, first.output_units[output], input, frequency_hz, response, system)


def output_response(
    model: TorsionStateSpace, k: int | slice, omega: np.ndarray, input: int = 0
) -> np.ndarray:
    """H_k(iω) of output k (or of a slice of outputs: rows) per unit `input`, in the modal form of the exact
    stepper: the rigid roll's double integrator in closed form, the rest of A diagonalized
    (Σ cv g / (iω − λ)), O(n) per frequency after one eigendecomposition (the prony models have 700
    states); python-control's dense solve per frequency where that form does not exist (ill-conditioned
    eigenvectors)."""
    stepper = model.stepper()
    rows = np.atleast_1d(np.arange(len(model.output_units))[k])
    if not stepper.modal:
        import control  # only here: the modal form is the rule, and plotting need not load it

        h = np.asarray(control.frequency_response(model.ss, omega).complex)[rows, input]
        return h if isinstance(k, slice) else h[0]
    s = 1j * omega[None, :]
    # The stepper keeps one mode of each conjugate pair with its output weight doubled: here each kept
    # pair mode gives back its two terms, half the weight each.
    half = np.where(stepper.pair, 0.5, 1.0)
    weights = stepper.cv[rows] * (stepper.g[:, input] * half)[None, :]  # (outputs, modes)
    h = weights @ (1.0 / (s - stepper.lam[:, None])) + stepper.d[rows, input, None]
    mirrored = np.conj(weights[:, stepper.pair])
    h = h + mirrored @ (1.0 / (s - np.conj(stepper.lam[stepper.pair])[:, None]))
    gains = stepper.rigid_gain[:, input] if stepper.rigid else ()
    for (i, j), rate, gain in zip(stepper.rigid, stepper.rigid_rate, gains, strict=True):
        velocity = gain / s  # ẋ_j = gain u, ẋ_i = rate x_j
        h = h + stepper.c[rows, j, None] * velocity + stepper.c[rows, i, None] * rate * velocity / s
    return h if isinstance(k, slice) else h[0]


def default_band(models: dict[str, TorsionStateSpace], n_modes: int = 8, points: int = 400) -> np.ndarray:
    """Log-spaced frequencies [Hz] from half the lowest to 1.5 times the n-th elastic system frequency
    (undamped, of the full models).

    Parameters
    ----------
    models : dict
        Law -> model.
    n_modes : int
        The system mode that sets the top.
    points : int

    Returns
    -------
    numpy.ndarray
    """
    models = as_models(models)
    lowest = min(m.omega[1] for m in models.values()) / (2 * np.pi)
    highest = max(m.omega[min(n_modes, m.omega.size - 1)] for m in models.values()) / (2 * np.pi)
    return np.geomspace(0.5 * lowest, 1.5 * highest, points)


def read_band(value: object, field: str) -> tuple[float, float]:
    """A band (low, high) [Hz] from a pair of numbers in Hz or of values with units, 0 < low < high."""
    if not (isinstance(value, tuple | list) and len(value) == 2):
        raise InputError(field, f"must be (LOW, HIGH) in Hz or with units; got {value!r}")
    low, high = (quantity_in(v, "Hz", field) for v in value)
    if not low < high:
        raise InputError(field, f"LOW < HIGH needed; got {low:g} Hz, {high:g} Hz")
    return low, high


def frequency_range(low: float | str, high: float | str, points: int = 400) -> np.ndarray:
    """Log-spaced frequencies [Hz] over a band given by a user (0 < low < high).

    Parameters
    ----------
    low, high : float or str
        [Hz], or with units (``"2 Hz"``, ``"600 rad/s"``).
    points : int
    """
    low_hz, high_hz = read_band((low, high), "frequency")
    if isinstance(points, bool) or not isinstance(points, numbers.Integral) or points < 2:
        raise InputError("points", f"must be an integer >= 2; got {points!r}")
    return np.geomspace(low_hz, high_hz, points)
