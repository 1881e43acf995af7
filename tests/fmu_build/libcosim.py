"""Test and benchmark hosts: libcosimpy (libcosim's C++ stepping loop) and a plain C host (no Python)."""

from __future__ import annotations

import os
import subprocess
import sysconfig
from dataclasses import dataclass
from pathlib import Path

import numpy as np


def run_libcosim(
    fmu: str | Path,
    time: np.ndarray,
    torque: np.ndarray,
    input_name: str,
    outputs: list[str],
    initial: dict[str, float] | None = None,
):
    """Output name -> values after each step (at times time[1:]), the input held over each step; `initial`:
    variables set before initialization (a tunable FMU's parameters)."""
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
    for name, value in (initial or {}).items():
        if not execution.real_initial_value(slave, refs[name], float(value)):
            raise RuntimeError(f"libcosim refused the initial value of {name}")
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
    import fmpy

    host = folder / "fmi_c_host"
    if not host.exists():
        include = Path(fmpy.__file__).parent / "c-code"
        flags = ["-O2", "-g", "-std=gnu99", f"-I{include}"]
        subprocess.run(["cc", *flags, str(C_HOST_SOURCE), "-o", str(host), "-ldl", "-lm"], check=True)
    return host


@dataclass(frozen=True)
class UnpackedFmu:
    """An FMU unpacked for the C host: its binary, GUID, resources URI, output count and environment."""

    binary: Path
    guid: str
    resources: str
    n_outputs: int
    environment: dict

    def command(self, host: Path, mode: str, *extra: str) -> list[str]:
        return [str(host), mode, str(self.binary), self.guid, self.resources, *extra]


def unpack_for_c_host(fmu: Path, folder: Path) -> UnpackedFmu:
    """Unpack `fmu` below `folder` and say how a plain C process loads it.

    A pythonfmu binary does not link libpython: a plain C host must preload it and point the embedded
    interpreter at numpy (the "LD_PRELOAD trick" pythonfmu's README gives for native hosts); one BLAS
    thread, as a host's own process would set it. The native binary needs none of this.
    """
    import fmpy

    unzipped = Path(fmpy.extract(str(fmu), unzipdir=str(folder / f"x-{fmu.stem}")))
    md = fmpy.read_model_description(str(fmu))
    environment = dict(os.environ)
    if (unzipped / "resources" / "slavemodule.txt").exists():
        libpython = Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")
        environment |= {
            "LD_PRELOAD": str(libpython),
            "PYTHONPATH": sysconfig.get_paths()["purelib"],
            "OPENBLAS_NUM_THREADS": "1",
        }
    return UnpackedFmu(
        next(unzipped.glob("binaries/linux64/*.so")),
        md.guid,
        (unzipped / "resources").as_uri(),
        sum(v.causality == "output" for v in md.modelVariables),
        environment,
    )
