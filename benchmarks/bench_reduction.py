"""Reduction benchmark (issue 21): per atlas-fire assumption, the states of the full and the default
(balanced, 1e-6) model, the reduction's own time, its a-priori bound and measured error, the fastest
eigenvalue, the chug transient's difference, and the Model Exchange FMU's cost under fmpy's CVode
(relative tolerance 1e-8): seconds per simulated second net of fmpy's fixed set-up, min / median of three,
and CVode's right-hand sides per simulated second. Three runs per model (issue 34): a constant torque from
rest over the first 0.1 s (the step sets every kept mode ringing: the costliest tenth, and short enough
for the stiff full models), over a whole simulated second (the reduced models), and the main job's chug
sampled every 0.5 ms over a second, as a host with a sampled input drives it (the reduced models).

    .venv/bin/python -m benchmarks.bench_reduction
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.bench_propellant import machine
from fmu_build.builder import build_fmu
from modal_model import load_case
from modal_model.models import FULL, ModelOptions, torsion_model
from modal_model.statespace.reduction import Reduction
from response.signals import Chug
from response.threads import one_thread

#: The simulated time of the runs of every model, full ones included (the step's costliest tenth), and of the
#: reduced models' runs over a simulated second.
ME_DURATION = 0.1
ME_SECOND = 1.0
#: The main job's grid (its chug run's step) [s]: the sampled input's interval.
CHUG_STEP = 5e-4
#: Runs per FMU: the machine is shared, so the figures are the minimum and the median.
REPEAT = 3


def step_from_rest(duration: float) -> tuple[np.ndarray, float]:
    """A constant 100 kN·m from rest, recorded every 0.1 ms: (fmpy's input, output interval [s])."""
    signal = np.array([(0.0, 1e5), (duration, 1e5)], dtype=[("time", "f8"), ("booster_torque", "f8")])
    return signal, 1e-4


def sampled_chug(duration: float) -> tuple[np.ndarray, float]:
    """The chug (:class:`response.signals.Chug`) sampled every :data:`CHUG_STEP` and held, each sample's
    change given to fmpy as a discontinuity (two rows at its time): fmpy then restarts CVode there. Given as
    samples alone, fmpy holds each one over an output interval without telling CVode, whose error test
    then failed down to h = 1e-10 at 1e-8 for three of the four reduced models (docs/VALIDATION.md
    section 17)."""
    t = np.arange(0.0, duration + CHUG_STEP / 2, CHUG_STEP)
    u = Chug().torque(t)
    signal = np.zeros(2 * t.size - 1, dtype=[("time", "f8"), ("booster_torque", "f8")])
    signal["time"], signal["booster_torque"] = np.repeat(t, 2)[1:], np.repeat(u, 2)[:-1]
    return signal, CHUG_STEP


def _cvode_run(path: Path, outputs: list[str], duration: float, drive) -> tuple[float, int]:
    """One fmpy Model Exchange run under CVode (relative tolerance 1e-8) of `drive`'s input
    (:func:`step_from_rest` or :func:`sampled_chug`): its wall time [s] and the right-hand sides CVode asked
    for (its own and its finite-difference Jacobian's columns: each one a call of the FMU through fmpy)."""
    import fmpy
    import fmpy.sundials

    signal, interval = drive(duration)
    calls = [0]
    rhs = fmpy.sundials.CVodeSolver.f

    def counted(self, *args):
        calls[0] += 1
        return rhs(self, *args)

    fmpy.sundials.CVodeSolver.f = counted
    start = time.perf_counter()
    try:
        fmpy.simulate_fmu(
            str(path),
            fmi_type="ModelExchange",
            solver="CVode",
            relative_tolerance=1e-8,
            stop_time=duration,
            output_interval=interval,
            input=signal,
            output=outputs,
            validate=False,
        )
    finally:
        fmpy.sundials.CVodeSolver.f = rhs
    return time.perf_counter() - start, calls[0]


def model_exchange_cost(
    path: Path, outputs: list[str], duration: float = ME_DURATION, drive=step_from_rest
) -> str:
    """Wall seconds per simulated second of fmpy's CVode on the Model Exchange interface (the host's
    integrator sets the pace): min / median over :data:`REPEAT` runs of the run's time less fmpy's set-up
    (extracting, reading and instantiating the FMU: a run of one output interval, measured alongside);
    then the set-up [ms] and CVode's right-hand sides per simulated second (machine-independent)."""
    net, setup = [], []
    first_interval = drive(duration)[1]
    for _ in range(REPEAT):
        try:
            first, _ = _cvode_run(path, outputs, first_interval, drive)
            whole, calls = _cvode_run(path, outputs, duration, drive)
        except RuntimeError as exc:  # CVode gives up (mxstep) on the stiffest models
            return f"CVode gave up ({str(exc).split(': ')[-1][:50]})"
        setup.append(first)
        net.append((whole - first) / (duration - first_interval))
    return (
        f"{min(net):.2f} / {statistics.median(net):.2f} (set-up {1e3 * min(setup):.0f} ms, "
        f"{calls / duration:,.0f} right-hand sides/s)"
    )


def main() -> None:
    print(machine())
    case = load_case("atlas-fire")
    torque = Chug().torque(np.arange(0.0, 2.0 + 2.5e-4, 5e-4))
    print(
        "| assumption | states full → reduced | reduction [s] | bound | measured FRF error | chug error | "
        "fastest |λ| full → reduced [rad/s] | ME CVode s per simulated s, min / median, "
        "first 0.1 s of a step: full → reduced | reduced, a simulated second of the step | "
        "reduced, a second of the sampled chug | "
        "`--reduce 1e-4`: states, ME s/s (first 0.1 s) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for assumption in case.assumptions():
            with one_thread():
                start = time.perf_counter()
                full = torsion_model(case, assumption, FULL)
                built = time.perf_counter()
                reduced = torsion_model(case, assumption, ModelOptions())
                seconds = (time.perf_counter() - built) - (built - start)  # the reduction's own time
                y_full = full.stepper().simulate(torque, 5e-4)
                y_red = reduced.stepper().simulate(torque, 5e-4)
            scale = np.abs(y_full).max(axis=0)
            moving = scale > 0
            chug = (np.abs(y_red - y_full).max(axis=0)[moving] / scale[moving]).max()
            record = reduced.settings["reduction"]
            fastest = [np.abs(np.linalg.eigvals(np.asarray(m.ss.A))).max() for m in (full, reduced)]
            outputs = list(full.output_units)
            coarse = torsion_model(case, assumption, ModelOptions(reduction=Reduction(tolerance=1e-4)))
            costs = [
                model_exchange_cost(
                    build_fmu(m, Path(tmp) / f"{assumption}-{k}.fmu", backend="native"), outputs
                )
                for k, m in (("full", full), ("reduced", reduced), ("coarse", coarse))
            ]
            reduced_fmu = Path(tmp) / f"{assumption}-reduced.fmu"
            second = [
                model_exchange_cost(reduced_fmu, outputs, ME_SECOND, d)
                for d in (step_from_rest, sampled_chug)
            ]
            print(
                f"| {assumption} | {full.nstates} → {reduced.nstates} | {seconds:.2f} | "
                f"{record['bound_relative']:.1e} | {record['max_measured_error_relative']:.1e} | "
                f"{chug:.1e} | "
                f"{fastest[0]:.2e} → {fastest[1]:.2e} | {costs[0]} → {costs[1]} | "
                f"{second[0]} | {second[1]} | "
                f"{coarse.nstates}, {costs[2]} |"
            )


if __name__ == "__main__":
    main()
