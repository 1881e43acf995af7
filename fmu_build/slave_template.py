"""Run-time of the lvtorsion pythonfmu FMU: a linear state-space model stepped exactly (zero-order hold).

This file is the *template* of the slave module. :func:`fmu_build.builder.build_fmu` copies it into each FMU
under a module name unique to the case and assumption, with the class renamed to the model identifier
(pythonfmu finds the class by the literal pattern ``class <name>(Fmi2Slave):``, and FMUs loaded into one
process share one interpreter, so the modules must not collide). It imports numpy and pythonfmu only:
scipy loaded inside a pythonfmu FMU has crashed host processes at interpreter exit (PythonFMU issue 228).

The model travels as ``lvtorsion_model.npz`` in the FMU's resources, loaded with ``allow_pickle=False``.
Each step advances by the exact discretization of ẋ = A x + B u with u held constant over the step (ZOH),
for any step size: in the eigenbasis of A, with the rigid roll's double integrator in closed form
(:class:`ZohStepper`, O(n) per step), or, if the eigenvectors are ill conditioned, by
[Φ Γ; 0 I] = exp([A B; 0 0] h) with a numpy-only matrix exponential (Padé 13 with scaling and squaring).
The factors are cached per step size with a relative tolerance: importers pass steps that differ in the
last bits.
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


class ZohStepper:
    """Exact zero-order-hold stepping of ẋ = A x + B u, y = C x + D u for any step h > 0.

    Modal form (the default, O(n) per step): decoupled double integrators (a state that only integrates
    another state which only integrates the input: the rigid roll) are stepped in closed form, and the rest
    of A is diagonalized, A_e = V Λ V⁻¹, so that over a step with u held
    z ← e^{Λh} z + (e^{Λh} − 1) Λ⁻¹ (V⁻¹ B) u, exactly the ZOH discretization in other coordinates.
    Dense form (fallback when V is ill conditioned, cond > 1e8, or A has another structure):
    x ← Φ x + Γ u with [Φ Γ; 0 I] = exp([A B; 0 0] h). Both cache the step-size-dependent factors with a
    relative tolerance.
    """

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray):
        self.a, self.b, self.c, self.d = a, b[:, 0], c, d[:, 0]
        n = a.shape[0]
        rigid = []
        for i in range(n):
            nonzero = np.flatnonzero(a[i])
            if a[:, i].any() or nonzero.size != 1:
                continue
            j = int(nonzero[0])
            if j != i and not a[j].any() and np.count_nonzero(a[:, j]) == 1:
                rigid.append((i, j))
        self.rigid = rigid
        pairs = np.array([k for pair in rigid for k in pair], dtype=int)
        rest = np.setdiff1d(np.arange(n), pairs)
        self.rest = rest
        self.modal = False
        coupled = a[np.ix_(rest, pairs)].any() if rigid else False
        if rest.size and not coupled:
            lam, v = np.linalg.eig(a[np.ix_(rest, rest)])
            if np.linalg.cond(v) < 1e8:
                self.modal = True
                self.lam = lam
                self.g = np.linalg.inv(v) @ self.b[rest]
                self.cv = c[:, rest] @ v
                # Re(cv z) as one real product with z viewed as interleaved (re, im) pairs.
                self.cv_interleaved = np.empty((c.shape[0], 2 * rest.size))
                self.cv_interleaved[:, 0::2] = self.cv.real
                self.cv_interleaved[:, 1::2] = -self.cv.imag
                self.c_rigid = c[:, pairs]  # outputs from the rigid pairs' (position, velocity) states
                self.rigid_rate = np.array([a[i, j] for i, j in rigid])
                self.rigid_gain = np.array([self.b[j] for _, j in rigid])
        self._cache: list[tuple[float, tuple]] = []
        self.reset()

    def reset(self) -> None:
        if self.modal:
            self.xr = np.zeros(2 * len(self.rigid))  # (position, velocity) of each rigid pair
            self.z = np.zeros(self.rest.size, dtype=complex)
        else:
            self.x = np.zeros(self.a.shape[0])

    def _factors(self, h: float) -> tuple:
        for step, factors in self._cache:
            if abs(h - step) <= STEP_TOLERANCE * step:
                return factors
        if self.modal:
            lh = self.lam * h
            small = np.abs(lh) < 1e-8
            integral = np.where(small, h * (1.0 + 0.5 * lh), np.expm1(lh) / np.where(small, 1.0, self.lam))
            factors = (np.exp(lh), integral * self.g)
        else:
            phi, gamma = zoh(self.a, self.b[:, None], h)
            factors = (phi, gamma[:, 0])
        self._cache = [(h, factors), *self._cache[: CACHE_SIZE - 1]]
        return factors

    def _step_rigid(self, xr: np.ndarray, u, h: float) -> None:
        """ẋ_pos = rate x_vel, ẋ_vel = gain u, exactly, in place (xr rows: pos0, vel0, pos1, ...).

        `u` is a scalar (one history: plain float arithmetic, cheaper than numpy on a few numbers) or a
        row of inputs (several histories at once).
        """
        if xr.ndim == 1:
            for k, (rate, gain) in enumerate(
                zip(self.rigid_rate.tolist(), self.rigid_gain.tolist(), strict=True)
            ):
                pos, vel = float(xr[2 * k]), float(xr[2 * k + 1])
                xr[2 * k] = pos + rate * h * (vel + 0.5 * gain * u * h)
                xr[2 * k + 1] = vel + gain * u * h
            return
        drive = (self.rigid_gain * h)[:, None] * u
        xr[0::2] += (self.rigid_rate * h)[:, None] * (xr[1::2] + 0.5 * drive)
        xr[1::2] += drive

    def step(self, u: float, h: float) -> None:
        """Advance by h with the input u held."""
        if self.modal:
            decay, drive = self._factors(h)
            self.z *= decay
            self.z += drive * u
            if self.rigid:
                self._step_rigid(self.xr, u, h)
        else:
            phi, gamma = self._factors(h)
            self.x = phi @ self.x + gamma * u

    def outputs(self, u: float) -> np.ndarray:
        """y = C x + D u at the current state."""
        if self.modal:
            return self.cv_interleaved @ self.z.view(np.float64) + self.c_rigid @ self.xr + self.d * u
        return self.c @ self.x + self.d * u

    def simulate(self, u: np.ndarray, h: float) -> np.ndarray:
        """Outputs y_k = C x_k + D u_k on a uniform grid from rest, for k input histories at once.

        Parameters
        ----------
        u : numpy.ndarray
            Inputs, shape (N,) or (N, k): u[i] is held over [t_i, t_i+1).
        h : float
            Step [s].

        Returns
        -------
        numpy.ndarray
            Shape (N, n_outputs) or (N, n_outputs, k).
        """
        u = np.asarray(u, dtype=float)
        single = u.ndim == 1
        u2 = u[:, None] if single else u
        n_t, k = u2.shape
        y = np.empty((n_t, self.c.shape[0], k))
        if self.modal:
            decay, drive = self._factors(h)
            z = np.zeros((self.rest.size, k), dtype=complex)
            xr = np.zeros((2 * len(self.rigid), k))
            for i in range(n_t):
                ui = u2[i]
                y[i] = (self.cv @ z).real + self.c_rigid @ xr + np.outer(self.d, ui)
                z = decay[:, None] * z + drive[:, None] * ui
                if self.rigid:
                    self._step_rigid(xr, ui, h)
        else:
            phi, gamma = self._factors(h)
            x = np.zeros((self.a.shape[0], k))
            for i in range(n_t):
                y[i] = self.c @ x + np.outer(self.d, u2[i])
                x = phi @ x + np.outer(gamma, u2[i])
        return y[:, :, 0] if single else y

    def state(self) -> list[float]:
        """The full internal state as plain floats (exact round trip)."""
        if self.modal:
            return self.xr.tolist() + self.z.real.tolist() + self.z.imag.tolist()
        return self.x.tolist()

    def set_state(self, values: list[float]) -> None:
        values = np.array(values, dtype=float)
        if self.modal:
            p, m = 2 * len(self.rigid), self.rest.size
            self.xr = values[:p].copy()
            self.z = values[p : p + m] + 1j * values[p + m :]
        else:
            self.x = values.copy()


class TorsionSlave(Fmi2Slave):
    """Co-simulation slave of an lvtorsion state-space model (one input, named outputs)."""

    author = "lvtorsion"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with np.load(f"{self.resources}/{MODEL_FILE}", allow_pickle=False) as data:
            self._a = np.array(data["A"], dtype=float)
            self._b = np.array(data["B"], dtype=float)
            self._c = np.array(data["C"], dtype=float)
            self._d = np.array(data["D"], dtype=float)
            self._input = str(data["input_names"][0])
            self._outputs = [str(x) for x in data["output_names"]]
            descriptions = {
                str(k): str(v)
                for k, v in zip(data["description_keys"], data["description_values"], strict=True)
            }
        self._stepper = ZohStepper(self._a, self._b, self._c, self._d)
        self._u = 0.0
        self._y: list[float] | None = None  # outputs of the current input and state; None: recompute
        # Getters and a setter instead of attributes: an output read after fmi2SetReal belongs to the new
        # input (direct feedthrough), computed once per change, as in the native FMU.
        self.register_variable(
            Real(
                self._input,
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description=descriptions.get(self._input),
                getter=lambda: self._u,
                setter=self._set_input,
            )
        )
        for k, name in enumerate(self._outputs):
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous,
                    description=descriptions.get(name),
                    getter=lambda k=k: self._current_outputs()[k],
                    setter=lambda value, name=name: self._refuse_output(name),
                )
            )

    def _set_input(self, value: float) -> None:
        self._u = float(value)
        self._y = None

    def _refuse_output(self, name: str) -> None:
        # Raising here would make pythonfmu's wrapper return fmi2Fatal; say it and keep the output instead.
        self.log(f"fmi2SetReal: {name} is an output and cannot be set (ignored)", Fmi2Status.error)

    def _current_outputs(self) -> list[float]:
        if self._y is None:
            self._y = self._stepper.outputs(self._u).tolist()
        return self._y

    def do_step(self, current_time: float, step_size: float) -> bool:
        u = self._u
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
        self._stepper.step(u, step_size)
        self._y = None
        return True

    # The default FMU state holds the registered variables only and would silently lose the state vector.
    def _get_fmu_state(self) -> dict:
        # The input and the stepper's state; the outputs follow from them (and have no real setter).
        return {self._input: self._u, "__state__": self._stepper.state()}

    def _set_fmu_state(self, state: dict) -> None:
        state = dict(state)
        self._stepper.set_state(state.pop("__state__"))
        super()._set_fmu_state(state)  # the input, through its setter
        self._y = None
