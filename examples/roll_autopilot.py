"""A roll autopilot closed around the atlas-fire torsion model, per propellant assumption (python-control).

The vehicle gets two ports: a roll-control torque at station 1 (the vernier engines at the aft end of the
sustainer) and a rate gyro at station 19 (its forward end, below the adapter): actuator and sensor are not
collocated, so the torsion modes between them enter the loop. The autopilot is a PD law on the gyro's
angle and rate through a first-order actuator lag, designed on the rigid body alone (crossover 2 Hz):

    roll_control_torque = -(Kp gyro_angle + Kd gyro_rate) / (tau s + 1)

``control.interconnect`` closes it on each assumption's state-space model (elastic, viscoelastic, causal
prony, rigid propellant); the closed-loop poles say whether it is stable and how well the torsion modes are
damped, and the loop transfer function broken at the actuator gives the gain and phase margins. Prints a
table and writes a Bode figure of the loop.

    .venv/bin/python examples/roll_autopilot.py [--out FOLDER] [--crossover-hz 2]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import control
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from modal_model import load_case
from modal_model.models import torsion_model
from response.frequency import output_response

PORTS = (["roll_control_torque=1"], ["gyro_angle=angle:19", "gyro_rate=rate:19"])
ACTUATOR_LAG_S = 0.02  # first-order actuator, 8 Hz


def autopilot(inertia: float, crossover_hz: float) -> control.StateSpace:
    """PD on the gyro angle and rate with the actuator lag, for the rigid vehicle 1 / (J s^2): crossover at
    `crossover_hz` with the PD zero a quarter of it below (about 60 degrees of rigid-body phase margin)."""
    wc = 2 * np.pi * crossover_hz
    kd, kp = inertia * wc, inertia * wc**2 / 4
    tau = ACTUATOR_LAG_S
    return control.ss(
        [[-1 / tau]],
        [[-kp / tau, -kd / tau]],
        [[1.0]],
        [[0.0, 0.0]],
        inputs=["gyro_angle", "gyro_rate"],
        outputs=["roll_control_torque"],
        states=["actuator"],
        name="autopilot",
    )


def rigid_inertia(model) -> float:
    """J of the whole vehicle from the model itself: the rigid roll's angle per torque is 1 / (J s^2)."""
    w = np.array([1e-3])
    h = output_response(model, list(model.output_units).index("gyro_angle"), w, 1)
    return float(1.0 / (np.abs(h[0]) * w[0] ** 2))


def first_torsion_pole(poles: np.ndarray, omega: float) -> complex:
    """The closed-loop pole nearest the first elastic system frequency `omega` [rad/s] (upper half plane)."""
    upper = poles[poles.imag > 0]
    return complex(upper[np.argmin(np.abs(np.abs(upper) - omega))])


def loop(model, controller, w: np.ndarray) -> np.ndarray:
    """L(i w) broken at the actuator, negative-feedback convention: (Kp G_angle + Kd G_rate) / (tau s + 1)."""
    outputs = list(model.output_units)
    j = list(model.input_units).index("roll_control_torque")
    g = np.stack([output_response(model, outputs.index(n), w, j) for n in ("gyro_angle", "gyro_rate")])
    k = np.asarray(control.frequency_response(controller, w).complex)[0]  # (inputs, frequencies)
    return -(k * g).sum(axis=0)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/examples", help="folder for the figure")
    parser.add_argument("--crossover-hz", type=float, default=2.0, help="rigid-body crossover [Hz]")
    args = parser.parse_args(argv)
    case = load_case("atlas-fire").with_ports(*PORTS)
    w = 2 * np.pi * np.geomspace(0.05, 200.0, 4000)
    fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    print(f"roll autopilot, crossover {args.crossover_hz:g} Hz (rigid-body design), gyro at 19, torque at 1")
    print(f"{'propellant':14s} {'stable':>6s} {'PM deg':>7s} {'at Hz':>6s} {'GM dB':>7s} {'at Hz':>6s}"
          f"  first torsion mode, closed loop")  # fmt: skip
    for assumption in case.assumptions():
        model = torsion_model(case, assumption)
        controller = autopilot(rigid_inertia(model), args.crossover_hz)
        closed = control.interconnect(
            [model.ss, controller],
            inplist=["booster_torque"],
            outlist=["gyro_rate", "propellant_interface_shear_stress_36"],
            check_unused=False,
        )
        poles = np.linalg.eigvals(np.asarray(closed.A))
        stable = bool(np.all(poles.real < 0))
        first = first_torsion_pole(poles, model.omega[1])
        gm, pm, _, wpc, wgc, _ = control.stability_margins(control.frd(loop(model, controller, w), w))
        gm_db = 20 * np.log10(gm) if np.isfinite(gm) and gm > 0 else np.inf
        print(
            f"{assumption:14s} {'yes' if stable else 'NO':>6s} {pm:7.1f} {wgc / 2 / np.pi:6.2f} {gm_db:7.1f} "
            f"{wpc / 2 / np.pi:6.2f}  {abs(first) / 2 / np.pi:7.2f} Hz, zeta {-first.real / abs(first):.4f}"
        )
        h = loop(model, controller, w)
        ax_m.semilogx(w / 2 / np.pi, 20 * np.log10(np.abs(h)), label=assumption, lw=0.9)
        ax_p.semilogx(w / 2 / np.pi, np.degrees(np.unwrap(np.angle(h))), lw=0.9)
    ax_m.axhline(0.0, color="k", lw=0.5)
    ax_m.set_ylabel("|L| [dB]")
    ax_m.set_title("Roll loop broken at the actuator (torque at 1, gyro at 19)")
    ax_m.legend()
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out / "roll_autopilot.png", dpi=120)
    print(f"wrote {out / 'roll_autopilot.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
