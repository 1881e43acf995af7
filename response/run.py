"""Running torsion FMUs with fmpy, and the state-space reference they must equal."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modal_model import InputError
from modal_model.errors import require
from modal_model.statespace.model import TorsionStateSpace
from modal_model.units import quantity_in

from .signals import sampled_torque


class FmuRunError(RuntimeError):
    """An FMU run stopped early or reported an error (fmpy ends a run quietly when a step fails)."""


@dataclass(frozen=True, eq=False)
class TimeHistory:
    """Input and outputs on the communication grid (result object).

    Attributes
    ----------
    time : numpy.ndarray
        Communication points [s].
    input_name : str
    input : numpy.ndarray
        Input held over each step (ZOH), value at each communication point [N·m].
    outputs : dict
        Output name -> values at the communication points (SI units of the model).
    source : str
        What produced it (FMU path or "state-space").
    """

    time: np.ndarray
    input_name: str
    input: np.ndarray
    outputs: dict[str, np.ndarray]
    source: str


def run_fmu(
    fmu: str | Path, time: np.ndarray, torque: np.ndarray, input_name: str, outputs: list[str]
) -> TimeHistory:
    """Run an FMU with fmpy on a uniform grid, the input held constant over each step.

    Parameters
    ----------
    fmu : str or Path
    time : numpy.ndarray
        The uniform grid [s].
    torque : numpy.ndarray
        The input at each grid point [N·m].
    input_name : str
        The FMU's input it drives.
    outputs : list of str

    Returns
    -------
    TimeHistory

    Raises
    ------
    FmuRunError
        If the result is shorter than the grid (a failed step), with the FMU's log messages.
    """
    require(fmu, str | Path, "fmu", "the path of an FMU")
    import fmpy

    time = np.asarray(time, dtype=float)
    step = float(time[1] - time[0])
    signal = np.zeros(time.size, dtype=[("time", "f8"), (input_name, "f8")])
    signal["time"], signal[input_name] = time, torque
    messages: list[str] = []

    def logger(component, instance, status, category, message):
        messages.append(message.decode(errors="replace") if isinstance(message, bytes) else str(message))

    result = fmpy.simulate_fmu(
        str(fmu),
        start_time=float(time[0]),
        stop_time=float(time[-1]),
        output_interval=step,
        input=signal,
        output=outputs,
        logger=logger,
        debug_logging=True,  # the FMU forwards its messages only with logging on; it logs errors only
        validate=False,
    )
    if result["time"].size != time.size or abs(result["time"][-1] - time[-1]) > 1e-9 * max(
        1.0, abs(time[-1])
    ):
        reached = result["time"][-1] if result["time"].size else time[0]
        detail = "; ".join(messages[-3:]) or "no log message"
        raise FmuRunError(f"{Path(fmu).name}: run stopped at t = {reached:g} s of {time[-1]:g} s ({detail})")
    return TimeHistory(
        time,
        input_name,
        np.asarray(torque, dtype=float),
        {name: np.asarray(result[name], dtype=float) for name in outputs},
        str(fmu),
    )


def run_statespace(model: TorsionStateSpace, time: np.ndarray, torque: np.ndarray) -> TimeHistory:
    """The reference: ``control.forced_response`` of ``c2d(model, step, 'zoh')`` on the same grid, the
    torque at the first input (port inputs, if any, zero).

    Parameters
    ----------
    model : TorsionStateSpace
    time : numpy.ndarray
        The uniform grid [s].
    torque : numpy.ndarray
        [N·m] at each grid point.

    Returns
    -------
    TimeHistory
    """
    require(model, TorsionStateSpace, "model", "a model (torsion_model)")
    import control  # here: a script that never asks for this reference does not load python-control

    time = np.asarray(time, dtype=float)
    step = float(time[1] - time[0])
    discrete = control.c2d(model.ss, step, "zoh")
    inputs = np.zeros((len(model.input_units), time.size))
    inputs[0] = torque
    response = control.forced_response(
        discrete, T=time - time[0], U=inputs if inputs.shape[0] > 1 else inputs[0]
    )
    y = np.atleast_2d(response.outputs)
    names = list(model.output_units)
    return TimeHistory(
        time,
        next(iter(model.input_units)),
        np.asarray(torque, dtype=float),
        {name: y[i] for i, name in enumerate(names)},
        "state-space",
    )


def run_length(duration: object, step: object) -> tuple[float, float]:
    """A run's duration and step [s] (numbers in s, or with units), checked: the step at most a tenth of
    the duration, at most 2,000,000 steps."""
    duration, step = quantity_in(duration, "s", "duration"), quantity_in(step, "s", "step")
    if not step <= duration / 10:
        raise InputError("step", f"must be > 0 and at most a tenth of the duration; got {step!r} s")
    if duration / step > 2_000_000:
        raise InputError("step", "more than 2,000,000 steps: use a larger step or a shorter duration")
    return duration, step


def transient_response(
    model: TorsionStateSpace,
    signal,
    *,
    duration: float | str = 2.0,
    step: float | str = 5e-4,
    input: str | None = None,
) -> TimeHistory:
    """The model's outputs from rest under a torque signal held over each step: the exact zero-order hold
    the FMUs step with (no integration error at any step), on the grid 0, step, ..., duration.

    Parameters
    ----------
    model : TorsionStateSpace
    signal : Chug, SineDwell, Chirp or MeasuredTrace
        Its ``torque(t)`` [N·m] is sampled at each grid point and held to the next.
    duration, step : float or str
        [s], or with units (``"2 s"``, ``"0.5 ms"``); at most 2,000,000 steps.
    input : str, optional
        The input the torque enters at (default the model's first, the booster torque; the others zero).

    Returns
    -------
    TimeHistory
    """
    require(model, TorsionStateSpace, "model", "a model (torsion_model)")
    duration, step = run_length(duration, step)
    inputs = list(model.input_units)
    name = inputs[0] if input is None else input
    if name not in inputs:
        raise InputError("input_signal", f"unknown input {name!r}; allowed: {', '.join(inputs)}")
    time = np.arange(0.0, duration + 0.5 * step, step)
    torque = sampled_torque(signal, time)
    y = model.stepper().simulate(torque, step, inputs.index(name))
    outputs = {n: y[:, i] for i, n in enumerate(model.output_units)}
    return TimeHistory(time, name, torque, outputs, "state-space (exact zero-order hold)")


def max_relative_difference(a: TimeHistory, b: TimeHistory) -> float:
    """max over outputs of max |a − b| / max |b| (outputs that are identically zero in both count as 0)."""
    worst = 0.0
    for name, ref in b.outputs.items():
        scale = np.abs(ref).max()
        diff = np.abs(a.outputs[name] - ref).max()
        worst = max(worst, diff / scale if scale > 0 else (0.0 if diff == 0 else np.inf))
    return float(worst)
