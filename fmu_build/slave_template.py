"""Run-time of the lvtorsion pythonfmu FMU: a linear state-space model stepped exactly (zero-order hold).

This file is the *template* of the slave module. :func:`fmu_build.builder.build_fmu` copies it into each FMU
under a module name unique to the case and assumption, with the class renamed to the model identifier
(pythonfmu finds the class by the literal pattern ``class <name>(Fmi2Slave):``, and FMUs loaded into one
process share one interpreter, so the modules must not collide). It imports numpy and pythonfmu only:
scipy loaded inside a pythonfmu FMU has crashed host processes at interpreter exit (PythonFMU issue 228).

The model travels as ``lvtorsion_model.npz`` in the FMU's resources, loaded with ``allow_pickle=False``.
Each step advances by the exact discretization of ẋ = A x + B u with u held constant over the step (ZOH):
[Φ Γ; 0 I] = exp([A B; 0 0] h), with a numpy-only matrix exponential (Padé 13 with scaling and squaring),
cached per step size with a relative tolerance, because importers pass steps that differ in the last bits.
"""

from __future__ import annotations

import math

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

MODEL_FILE = "lvtorsion_model.npz"
STEP_TOLERANCE = 1e-12  # relative: steps closer than this share one discretization
CACHE_SIZE = 8

# Padé 13 coefficients and the scaling threshold θ13 (Higham, SIAM J. Matrix Anal. Appl. 26, 2005).
_PADE13 = (
    64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0, 129060195264000.0,
    10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0,
)  # fmt: skip
_THETA13 = 5.371920351148152


def expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring with the [13/13] Padé approximant (numpy only)."""
    n = a.shape[0]
    norm = np.abs(a).sum(axis=0).max()
    s = max(0, math.ceil(math.log2(norm / _THETA13))) if norm > _THETA13 else 0
    a = a / 2.0**s
    b = _PADE13
    ident = np.eye(n)
    a2 = a @ a
    a4 = a2 @ a2
    a6 = a4 @ a2
    u = a @ (a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * ident)
    v = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * ident
    r = np.linalg.solve(v - u, v + u)
    for _ in range(s):
        r = r @ r
    return r


def zoh(a: np.ndarray, b: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretization (Φ, Γ) of (A, B) for the step h > 0."""
    n, m = b.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a * h
    block[:n, n:] = b * h
    e = expm(block)
    return e[:n, :n], e[:n, n:]


class TorsionSlave(Fmi2Slave):
    """Co-simulation slave of an lvtorsion state-space model (one input, named outputs)."""

    author = "lvtorsion"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with np.load(f"{self.resources}/{MODEL_FILE}", allow_pickle=False) as data:
            self._a = np.array(data["A"], dtype=float)
            self._b = np.array(data["B"], dtype=float)
            self._c = np.array(data["C"], dtype=float)
            self._d = np.array(data["D"], dtype=float)[:, 0]
            self._input = str(data["input_names"][0])
            self._outputs = [str(x) for x in data["output_names"]]
            descriptions = {
                str(k): str(v)
                for k, v in zip(data["description_keys"], data["description_values"], strict=True)
            }
        self._x = np.zeros(self._a.shape[0])
        self._cache: list[tuple[float, np.ndarray, np.ndarray]] = []
        setattr(self, self._input, 0.0)
        self.register_variable(
            Real(
                self._input,
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description=descriptions.get(self._input),
            )
        )
        for name in self._outputs:
            setattr(self, name, 0.0)
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous,
                    description=descriptions.get(name),
                )
            )

    def _discretization(self, h: float) -> tuple[np.ndarray, np.ndarray]:
        for step, phi, gamma in self._cache:
            if abs(h - step) <= STEP_TOLERANCE * step:
                return phi, gamma
        phi, gamma = zoh(self._a, self._b, h)
        self._cache = [(h, phi, gamma[:, 0]), *self._cache[: CACHE_SIZE - 1]]
        return phi, gamma[:, 0]

    def _update_outputs(self, u: float) -> None:
        for name, value in zip(self._outputs, self._c @ self._x + self._d * u, strict=True):
            setattr(self, name, float(value))

    def exit_initialization_mode(self):
        u = float(getattr(self, self._input))
        if math.isfinite(u):
            self._update_outputs(u)

    def do_step(self, current_time: float, step_size: float) -> bool:
        u = float(getattr(self, self._input))
        if not math.isfinite(u):
            self.log(
                f"input {self._input} = {u} at t = {current_time} s is not finite: step rejected",
                Fmi2Status.error,
            )
            return False
        if not (math.isfinite(step_size) and step_size > 0.0):
            self.log(
                f"communication step {step_size} s at t = {current_time} s must be finite and > 0: "
                "step rejected",
                Fmi2Status.error,
            )
            return False
        phi, gamma = self._discretization(step_size)
        self._x = phi @ self._x + gamma * u
        self._update_outputs(u)
        return True

    # The default FMU state holds the registered variables only and would silently lose the state vector.
    def _get_fmu_state(self) -> dict:
        state = super()._get_fmu_state()
        state["__x__"] = self._x.tolist()
        return state

    def _set_fmu_state(self, state: dict) -> None:
        state = dict(state)
        self._x = np.array(state.pop("__x__"), dtype=float)
        super()._set_fmu_state(state)
