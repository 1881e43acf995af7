"""Test and benchmark hosts: libcosimpy (libcosim's C++ stepping loop) and a plain C host (no Python)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def run_libcosim(fmu: str | Path, time: np.ndarray, torque: np.ndarray, input_name: str, outputs: list[str]):
    """Output name -> values after each step (at times time[1:]), the input held over each step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    step_ns = round(float(time[1] - time[0]) * 1e9)
    execution = CosimExecution.from_step_size(step_ns)
    slave = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name="torsion"))
    manipulator = CosimManipulator.create_override()
    observer = CosimObserver.create_last_value()
    execution.add_manipulator(manipulator)
    execution.add_observer(observer)
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(slave)}
    vr_in, vr_out = refs[input_name], [refs[name] for name in outputs]
    values = np.zeros((len(time) - 1, len(outputs)))
    for k in range(len(time) - 1):
        manipulator.slave_real_values(slave, [vr_in], [float(torque[k])])
        if not execution.step(1):
            raise RuntimeError(f"libcosim step {k} failed")
        values[k] = observer.last_real_values(slave, vr_out)
    return {name: values[:, i] for i, name in enumerate(outputs)}


C_HOST_SOURCE = Path(__file__).parent / "fmi_c_host.c"


def compile_c_host(folder: Path) -> Path:
    """Compile tests/fmu_build/fmi_c_host.c (a Python-free FMI 2.0 host) with fmpy's FMI headers."""
    import subprocess

    import fmpy

    host = folder / "fmi_c_host"
    if not host.exists():
        include = Path(fmpy.__file__).parent / "c-code"
        subprocess.run(
            ["cc", "-O2", "-std=gnu99", f"-I{include}", str(C_HOST_SOURCE), "-o", str(host), "-ldl", "-lm"],
            check=True,
        )
    return host
