"""What several test modules share (not a test module itself): reference cases and signals, the full
model of a case, an independent quadrature and frequency-domain solve, an fmpy probe, the CLI runner."""

from __future__ import annotations

import ctypes
import dataclasses

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from modal_model import load_case
from modal_model.models import ModelOptions, torsion_model
from modal_model.statespace.reduction import NONE

BUILTIN_GEOMETRIES = ("atlas-fire", "disc-shaft-neoprene", "disc-shaft-steel")
#: The test case of our own: three inertias in a chain, two slices of different length.
CHAIN = "tests/cases/chain.toml"

#: The output signals of the atlas-fire models, in contract order (shared with the FMUs).
ATLAS_SLICES = ("29", "36", "37", "38")
CONTRACT_OUTPUTS = [
    "attach_angle",
    "attach_rate",
    "attach_accel",
    "booster_angle",
    "twist",
    "propellant_interface_torque",
    *(f"propellant_twist_{s}" for s in ATLAS_SLICES),
    *(f"propellant_interface_torque_{s}" for s in ATLAS_SLICES),
    *(f"propellant_interface_shear_stress_{s}" for s in ATLAS_SLICES),
]


def full_model(case, assumption: str, **options):
    """The case's full (unreduced) state-space model: what the physics tests check."""
    return torsion_model(case, assumption, ModelOptions(reduction=NONE, **options))


def atlas_with_input_at(station: str):
    """atlas-fire with the input torque at another station (at the attachment, 29, outputs feed through)."""
    case = load_case("atlas-fire")
    vehicle = dataclasses.replace(case.sections["vehicle"], input_station=station)
    return case.with_section("vehicle", vehicle)


def gauss_legendre(a: float, b: float, n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of an n-point Gauss–Legendre rule on [a, b]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return a + 0.5 * (b - a) * (x + 1.0), 0.5 * (b - a) * w


def chug(t, f=42.0, amplitude=2e5, onset=0.02):
    """A ramped, decaying quasi-sinusoid (the shape of a booster chug)."""
    tau = np.clip(t - onset, 0.0, None)
    envelope = np.clip(tau / 0.05, 0.0, 1.0) * np.exp(-np.clip(tau - 0.15, 0.0, None) / 0.1)
    return amplitude * envelope * np.sin(2 * np.pi * f * tau)


def direct_response(model, omega, output):
    """Solve [[K − ω²M + iωC + K_relax(ω), Gᵀ], [G, 0]] [z; μ] = [f; 0] in component coordinates (no null
    space, no modes, the Maxwell branches as complex stiffness), symmetrically equilibrated: the
    viscoelastic stiffnesses span eight decades. `model`: a SecondOrderModel."""
    n, n_c = model.mass.shape[0], model.constraint.shape[0]
    spec = model.rows[output]
    # ("sum", terms, input gains) or (kind, row): a sum of kinds plus the unit input's own share
    terms, gain = (spec[1], spec[2][0]) if spec[0] == "sum" else (((spec[0], spec[1]),), 0.0)
    out = []
    for w in omega:
        big = np.zeros((n + n_c, n + n_c), dtype=complex)
        big[:n, :n] = model.stiffness - w**2 * model.mass + 1j * w * model.damping
        for tau, k in model.relaxation:  # a Maxwell branch: k iωτ / (1 + iωτ) on its coordinates
            big[:n, :n] += (np.diag(k) if k.ndim == 1 else k) * 1j * w * tau / (1 + 1j * w * tau)
        big[:n, n:] = model.constraint.T
        big[n:, :n] = model.constraint
        d = np.ones(n + n_c)
        d[:n] = 1.0 / np.sqrt(np.abs(np.diag(big)[:n]))
        if n_c:
            d[n:] = 1.0 / np.abs(big[n:, :n] * d[:n]).max(axis=1)
        rhs = np.concatenate([model.force[:, 0], np.zeros(n_c)])
        z = d[:n] * np.linalg.solve(d[:, None] * big * d[None, :], d * rhs)[:n]
        factor = {"angle": 1.0, "rate": 1j * w, "accel": -(w**2)}
        out.append(sum(factor[kind] * (row @ z) for kind, row in terms) + gain)
    return np.array(out)


def logging_callbacks(messages: list[str]) -> fmi2CallbackFunctions:
    """FMI 2.0 callbacks that append each log message to `messages` (keep a reference while the FMU lives)."""

    def log(env, name, status, category, message):
        messages.append(message.decode())

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    libc = ctypes.CDLL(None)
    libc.calloc.restype = ctypes.c_void_p
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, size: libc.calloc(n, size))
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: libc.free(ctypes.c_void_p(p)))
    return callbacks


class Slave:
    """A low-level fmpy instance of an atlas-fire FMU with its log messages captured."""

    def __init__(self, path, *, start=True, logging=True, outputs=CONTRACT_OUTPUTS):
        self.md = read_model_description(str(path))
        self.messages = []
        self.outputs = outputs
        callbacks = self._callbacks = logging_callbacks(self.messages)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="probe",
        )
        self.fmu.instantiate(callbacks=callbacks, loggingOn=logging)
        if start:
            self.start()

    def start(self):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def run(self, t0, torques, h):
        out = []
        for k, u in enumerate(torques):
            self.fmu.setReal([self.vr["booster_torque"]], [u])
            self.fmu.doStep(t0 + k * h, h)
            out.append(self.fmu.getReal([self.vr[n] for n in self.outputs]))
        return np.array(out)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def run(capsys, *argv):
    """The command line in this process: (exit code, stdout, stderr)."""
    from response.cli import main

    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err
