"""The roll loop of examples/roll_autopilot.py as two FMUs in libcosim: the torsion model and the autopilot.

The torsion FMU is the native FMU of atlas-fire (elastic propellant) with the autopilot's ports: torque
input ``roll_control_torque`` at station 1, gyro outputs ``gyro_angle`` and ``gyro_rate`` at station 19.
The autopilot is a second, tiny FMU built here with pythonfmu: the same PD law and actuator lag, stepped
exactly. libcosimpy connects the gyro to the autopilot and the autopilot's torque to the vehicle, and a
booster-chug burst drives ``booster_torque`` through an override manipulator, at a 1 ms master step.

A fixed-step master exchanges values at the communication points: with no direct feedthrough on either side
this is exactly the sampled-data loop of the two zero-order-hold discretizations, which python-control
builds independently (``c2d`` of both, ``interconnect`` in discrete time). The run is checked against it,
and against the continuous loop under the same held disturbance, to show what the 1 ms exchange costs.

    .venv/bin/python examples/cosim_roll_loop.py [--out FOLDER]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import textwrap
from pathlib import Path

import control
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from roll_autopilot import ACTUATOR_LAG_S, PORTS, autopilot, rigid_inertia

from fmu_build.builder import build_fmu
from modal_model import load_case
from modal_model.models import torsion_model

STEP = 1e-3  # master step [s]
DURATION = 0.6  # [s]
WATCH = ["gyro_rate", "attach_accel", "propellant_interface_shear_stress_36"]

CONTROLLER = '''
import math
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class RollAutopilot(Fmi2Slave):
    """roll_control_torque = -(kp gyro_angle + kd gyro_rate) / (tau s + 1), exact for held inputs."""

    author = "lvtorsion examples"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.kp, self.kd, self.tau = {kp!r}, {kd!r}, {tau!r}
        self.gyro_angle = self.gyro_rate = self.roll_control_torque = 0.0
        continuous = Fmi2Variability.continuous
        for name in ("gyro_angle", "gyro_rate"):
            self.register_variable(Real(name, causality=Fmi2Causality.input, variability=continuous))
        output = Fmi2Causality.output
        self.register_variable(Real("roll_control_torque", causality=output, variability=continuous))

    def do_step(self, current_time, step_size):
        target = -(self.kp * self.gyro_angle + self.kd * self.gyro_rate)
        decay = math.exp(-step_size / self.tau)
        self.roll_control_torque = decay * self.roll_control_torque + (1.0 - decay) * target
        return True
'''


def build_controller(kp: float, kd: float, tau: float, folder: Path) -> Path:
    from pythonfmu import FmuBuilder

    script = folder / "roll_autopilot_fmu.py"
    script.write_text(textwrap.dedent(CONTROLLER.format(kp=kp, kd=kd, tau=tau)))
    return Path(FmuBuilder.build_FMU(script, dest=folder))


def chug_burst(t: np.ndarray) -> np.ndarray:
    """A 40 Hz booster-torque burst of 0.15 s [N*m]."""
    return 6e4 * np.sin(2 * np.pi * 40 * t) * (t < 0.15)


def run_libcosim(plant: Path, controller: Path, time: np.ndarray) -> dict[str, np.ndarray]:
    """Watched outputs of the torsion FMU after each master step (times time[1:])."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(round(STEP * 1e9))
    vehicle = execution.add_local_slave(CosimLocalSlave(fmu_path=str(plant), instance_name="torsion"))
    pilot = execution.add_local_slave(CosimLocalSlave(fmu_path=str(controller), instance_name="autopilot"))
    refs = [{v.name.decode(): v.reference for v in execution.slave_variables(s)} for s in (vehicle, pilot)]
    for name in ("gyro_angle", "gyro_rate"):
        execution.connect_real_variables(vehicle, refs[0][name], pilot, refs[1][name])
    torque = "roll_control_torque"
    execution.connect_real_variables(pilot, refs[1][torque], vehicle, refs[0][torque])
    manipulator, observer = CosimManipulator.create_override(), CosimObserver.create_last_value()
    execution.add_manipulator(manipulator)
    execution.add_observer(observer)
    disturbance = chug_burst(time)
    values = np.zeros((time.size - 1, len(WATCH)))
    for k in range(time.size - 1):
        manipulator.slave_real_values(vehicle, [refs[0]["booster_torque"]], [float(disturbance[k])])
        if not execution.step(1):
            raise RuntimeError(f"libcosim step {k} failed")
        values[k] = observer.last_real_values(vehicle, [refs[0][n] for n in WATCH])
    return {name: values[:, i] for i, name in enumerate(WATCH)}


def loop_references(model, controller: control.StateSpace, time: np.ndarray) -> tuple[dict, dict]:
    """The same loop by python-control, driven by the same held disturbance: sampled (c2d of both FMUs'
    models at the master step, closed in discrete time) and continuous (closed first, then c2d: the
    exact response of the continuous loop to the held disturbance)."""
    sampled = control.interconnect(
        [control.c2d(model.ss, STEP, "zoh"), control.c2d(controller, STEP, "zoh")],
        inplist=["booster_torque"],
        outlist=WATCH,
        check_unused=False,
    )
    closed = control.interconnect(
        [model.ss, controller], inplist=["booster_torque"], outlist=WATCH, check_unused=False
    )
    out = []
    for system in (sampled, control.c2d(closed, STEP, "zoh")):
        y = control.forced_response(system, T=time, U=chug_burst(time)).outputs
        out.append({name: y[i, 1:] for i, name in enumerate(WATCH)})
    return out[0], out[1]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/examples", help="folder for the FMUs")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    case = load_case("atlas-fire").with_ports(*PORTS)
    model = torsion_model(case, "elastic")
    controller = autopilot(rigid_inertia(model), 2.0)
    kp, kd = (-float(np.asarray(controller.B)[0, j]) * ACTUATOR_LAG_S for j in (0, 1))
    plant = build_fmu(model, out / "torsion.fmu", backend="native")
    with tempfile.TemporaryDirectory() as tmp:
        pilot = build_controller(kp, kd, ACTUATOR_LAG_S, Path(tmp))
        pilot = Path(pilot.replace(out / pilot.name))
    time = np.arange(0.0, DURATION + 0.5 * STEP, STEP)
    cosim = run_libcosim(plant, pilot, time)
    sampled, continuous = loop_references(model, controller, time)
    print(f"libcosim, torsion FMU (native) + autopilot FMU (pythonfmu), master step {STEP * 1e3:g} ms")
    print(f"{'output':40s} {'peak':>11s}  {'vs sampled loop':>15s}  {'vs continuous loop':>18s}")
    for name in WATCH:
        peak = np.abs(sampled[name]).max()
        d_s = np.abs(cosim[name] - sampled[name]).max() / peak
        d_c = np.abs(cosim[name] - continuous[name]).max() / peak
        print(f"{name:40s} {peak:11.4g}  {d_s:15.2e}  {d_c:18.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
