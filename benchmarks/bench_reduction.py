"""Reduction benchmark (issue 21): per atlas-fire assumption, the states of the full and the default
(balanced, 1e-6) model, the reduction's own time, its a-priori bound and measured error, the fastest
eigenvalue, the chug transient's difference, and the Model Exchange FMU's cost under fmpy's CVode
(relative tolerance 1e-8) for the full model and the reduced one: seconds per simulated second net of
fmpy's fixed set-up, min / median of three, and CVode's right-hand sides per simulated second.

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

#: The simulated time of the CVode runs: long enough to average, short enough for the stiff full models.
ME_DURATION = 0.1
#: Runs per FMU: the machine is shared, so the figures are the minimum and the median.
REPEAT = 3


def _cvode_run(path: Path, outputs: list[str], duration: float) -> tuple[float, int]:
    """One fmpy Model Exchange run under CVode (relative tolerance 1e-8), a constant torque from rest,
    outputs every 0.1 ms: its wall time [s] and the right-hand sides CVode asked for (its own and its
    finite-difference Jacobian's columns: each one a call of the FMU through fmpy)."""
    import fmpy
    import fmpy.sundials

    signal = np.array([(0.0, 1e5), (duration, 1e5)], dtype=[("time", "f8"), ("booster_torque", "f8")])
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
            output_interval=1e-4,
            input=signal,
            output=outputs,
            validate=False,
        )
    finally:
        fmpy.sundials.CVodeSolver.f = rhs
    return time.perf_counter() - start, calls[0]


def model_exchange_cost(path: Path, outputs: list[str], duration: float = ME_DURATION) -> str:
    """Wall seconds per simulated second of fmpy's CVode on the Model Exchange interface (the host's
    integrator sets the pace): min / median over :data:`REPEAT` runs of the run's time less fmpy's set-up
    (extracting, reading and instantiating the FMU: a run of one output interval, measured alongside);
    then the set-up [ms] and CVode's right-hand sides per simulated second (machine-independent)."""
    net, setup = [], []
    for _ in range(REPEAT):
        try:
            first, _ = _cvode_run(path, outputs, 1e-4)
            whole, calls = _cvode_run(path, outputs, duration)
        except RuntimeError as exc:  # CVode gives up (mxstep) on the stiffest models
            return f"CVode gave up ({str(exc).split(': ')[-1][:50]})"
        setup.append(first)
        net.append((whole - first) / (duration - 1e-4))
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
        "fastest |λ| full → reduced [rad/s] | ME CVode s per simulated s, min / median: full → reduced | "
        "`--reduce 1e-4`: states, ME s/s |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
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
            print(
                f"| {assumption} | {full.nstates} → {reduced.nstates} | {seconds:.2f} | "
                f"{record['bound_relative']:.1e} | {record['max_measured_error_relative']:.1e} | "
                f"{chug:.1e} | "
                f"{fastest[0]:.2e} → {fastest[1]:.2e} | {costs[0]} → {costs[1]} | "
                f"{coarse.nstates}, {costs[2]} |"
            )


if __name__ == "__main__":
    main()
