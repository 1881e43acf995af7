"""FMU benchmarks: per-step cost of the atlas-fire FMUs (pythonfmu and native backends) under fmpy (100,000
steps) against a no-op pythonfmu FMU with the same variables (one input, the 18 outputs), measured in the
same run, and in libcosimpy's C++ stepping loop; the native FMU as FMI 3.0 under fmpy. The full models
(the per-step cost of the largest); the Model Exchange cost of the full and the default reduced models is
benchmarks/bench_reduction.py's.

    .venv/bin/python -m benchmarks.bench_fmu
"""

from __future__ import annotations

import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

from benchmarks.bench_propellant import machine
from fmu_build.builder import build_fmu
from modal_model import load_case
from modal_model.models import FULL, torsion_model
from tests.fmu_build.libcosim import compile_c_host, unpack_for_c_host

STEPS = 100_000
H = 1e-4


def noop_fmu(folder: Path, outputs: list[str]) -> Path:
    """A pythonfmu FMU with the same input and outputs as ours (plain attributes, pythonfmu's own getters
    and setters) whose do_step does nothing: what pythonfmu itself costs per step."""
    from pythonfmu.builder import FmuBuilder

    script = folder / "lvtorsion_noop.py"
    script.write_text(
        textwrap.dedent(f"""
        from pythonfmu import Fmi2Causality, Fmi2Slave, Real

        class lvtorsion_noop(Fmi2Slave):
            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.booster_torque = 0.0
                self.register_variable(Real("booster_torque", causality=Fmi2Causality.input))
                for name in {outputs!r}:
                    setattr(self, name, 0.0)
                    self.register_variable(Real(name, causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                return True
    """)
    )
    return FmuBuilder.build_FMU(script, dest=folder / "noop.fmu")


def fmpy_cost(path: Path, outputs: list[str]) -> float:
    """Seconds per step of fmpy.simulate_fmu: the difference of a run of 2 N and one of N steps over N, so
    that extraction, instantiation (the prony models' 700-state eigendecomposition takes about a second)
    and the result's set-up cancel."""
    import fmpy

    def run(steps: int) -> float:
        t = np.arange(steps + 1) * H
        signal = np.zeros(t.size, dtype=[("time", "f8"), ("booster_torque", "f8")])
        signal["time"], signal["booster_torque"] = t, 1e5 * np.sin(2 * np.pi * 40 * t)
        start = time.perf_counter()
        result = fmpy.simulate_fmu(
            str(path), stop_time=t[-1], output_interval=H, input=signal, output=outputs, validate=False
        )
        elapsed = time.perf_counter() - start
        assert result["time"].size == t.size
        return elapsed

    return (run(2 * STEPS) - run(STEPS)) / STEPS


def libcosim_cost(path: Path, steps: int = STEPS) -> float:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(round(H * 1e9))
    execution.add_local_slave(CosimLocalSlave(fmu_path=str(path), instance_name="bench"))
    execution.step(1)  # instantiate and initialize outside the timing
    start = time.perf_counter()
    execution.step(steps)
    return (time.perf_counter() - start) / steps


def c_host_cost(path: Path, folder: Path, steps: int = STEPS) -> float:
    """Per-step cost of fmi2SetReal + fmi2DoStep + fmi2GetReal(outputs) in a plain C loop (no master)."""
    import subprocess

    fmu = unpack_for_c_host(path, folder)
    command = fmu.command(compile_c_host(folder), "time", str(steps), str(fmu.n_outputs))
    out = subprocess.run(command, capture_output=True, text=True, env=fmu.environment)
    if out.returncode != 0:
        raise RuntimeError(f"C host failed ({out.returncode}): {out.stderr.strip()[-300:]}")
    return float(out.stdout.strip())


def python_breakdown(model, folder: Path, steps: int = 20_000) -> str:
    """Where a pythonfmu step goes, in process (no wrapper, no importer): the slave's set_real, do_step and
    get_real of every output, and inside them the stepper's step and output product."""
    import timeit

    from fmu_build.slave_template import MODEL_FILE, TorsionSlave

    resources = folder / f"resources-{model.assumption}"
    resources.mkdir()
    np.savez(resources / MODEL_FILE, **model.arrays(), guid=np.array("bench"))
    slave = TorsionSlave(instance_name="bench", resources=str(resources))
    slave.setup_experiment(0.0)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    vrs = list(range(1, len(model.output_units) + 1))

    def cost(call) -> float:
        return timeit.timeit(call, number=steps) / steps * 1e6

    def one_step():
        slave.set_real([0], [1.0])
        slave.do_step(0.0, H)
        slave.get_real(vrs)

    stepper = slave._stepper
    return (
        f"set+step+get {cost(one_step):5.2f} us = set {cost(lambda: slave.set_real([0], [1.0])):4.2f} + "
        f"step {cost(lambda: slave.do_step(0.0, H)):4.2f} (stepper {cost(lambda: stepper.step(1.0, H)):4.2f})"
        f" + get {cost(lambda: (slave.set_real([0], [1.0]), slave.get_real(vrs))):4.2f} (output product "
        f"{cost(lambda: stepper.outputs(1.0).tolist()):4.2f}, set included)"
    )


def build(model, path: Path, backend: str, **options) -> Path:
    return build_fmu(model, path, backend=backend, **options)


def main() -> None:
    print(machine())
    case = load_case("atlas-fire")
    outputs = list(torsion_model(case, "rigid", FULL).output_units)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        noop = noop_fmu(folder, outputs)
        base_fmpy = fmpy_cost(noop, outputs)
        base_cosim = libcosim_cost(noop)
        print(f"no-op pythonfmu FMU ({len(outputs)} outputs): fmpy {base_fmpy * 1e6:7.1f} us/step   ", end="")
        print(f"libcosim {base_cosim * 1e6:7.1f} us/step")
        python_cost = {}
        for backend in ("pythonfmu", "native"):
            for assumption in case.assumptions():
                model = torsion_model(case, assumption, FULL)

                path = build(model, folder / f"{assumption}-{backend}.fmu", backend)
                f, c = fmpy_cost(path, outputs), libcosim_cost(path)
                print(f"{backend:9s} {assumption:12s} ({model.ss.nstates:3d} states): ", end="")
                print(f"fmpy {f * 1e6:7.1f} us/step ({f / base_fmpy:.2f}x no-op)   ", end="")
                print(f"libcosim {c * 1e6:7.1f} us/step ({c / base_cosim:.2f}x no-op)")
                own = c_host_cost(path, folder)
                if backend == "pythonfmu":
                    python_cost[assumption] = (c, own)
                    print(f"{'':9s} {'':12s} FMU alone in a C loop: {own * 1e6:7.2f} us/step")
                    print(f"{'':9s} {'':12s} in process: {python_breakdown(model, folder)}")
                else:
                    py_c, py_own = python_cost[assumption]
                    print(
                        f"{'':9s} {'':12s} FMU alone in a C loop: {own * 1e6:7.2f} us/step; native speed-up: "
                        f"{py_own / own:.0f}x alone, {py_c / c:.1f}x inside libcosim"
                    )
                    v3 = build(model, folder / f"{assumption}-fmi3.fmu", backend, fmi_version=3)
                    print(f"{'':9s} {'':12s} FMI 3.0 under fmpy {fmpy_cost(v3, outputs) * 1e6:7.1f} us/step")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
