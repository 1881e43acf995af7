"""Run-time of the lvtorsion pythonfmu FMU: a linear state-space model stepped exactly (zero-order hold).

This file is the *template* of the slave module. :mod:`fmu_build.pythonfmu_backend` copies it into each FMU
under a module name unique to the case and assumption, with the class renamed to the model identifier
(pythonfmu finds the class by the literal pattern ``class <name>(Fmi2Slave):``, and FMUs loaded into one
process share one interpreter, so the modules must not collide); the stepper :mod:`modal_model.statespace.zoh`
travels with it as a copy under a unique name too, so the FMU needs numpy and pythonfmu only.

The model travels as ``lvtorsion_model.npz`` in the FMU's resources, loaded with ``allow_pickle=False``.

The FMI 2.0 co-simulation state machine is the native FMU's (docs/FMU.md), as far as pythonfmu's C wrapper
lets the Python side decide: the wrapper turns any Python exception into fmi2Fatal and destroys the Python
instance, and returns fmi2OK for every other call except fmi2DoStep, whose ``False`` it returns as
fmi2Discard. So a forbidden call never raises here: it is logged with status fmi2Error, has no effect, and
moves the instance to the error state, where every later step is discarded and every output reads NaN.

Process exit (:func:`guard_wrapper_teardown`): pythonfmu's Linux wrapper (checked in 0.7.0) resets its
global interpreter handle, a ``std::shared_ptr``, from a library destructor that runs after the C++
runtime has already destroyed that handle at ``exit()`` (the library cannot be unloaded earlier: it has
GNU-unique symbols, so ``dlclose`` keeps it). That second release decrements a word of freed heap memory;
whether the host then aborts (``free(): corrupted unsorted chunks``) depends only on its heap layout, so it
seemed to need several instances of this FMU, while a no-op pythonfmu FMU has the same invalid access under
valgrind. The guard registers the wrapper's own exported ``finalizePythonInterpreter`` as an exit handler
of its own, which runs first (exit handlers run last in, first out): the handle is released once, while it
is alive, and both later releases find it empty.
"""

from __future__ import annotations

import json
import math
import os
import sys

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

from modal_model.statespace.zoh import ZohStepper  # the builder points this at the FMU's own copy

MODEL_FILE = "lvtorsion_model.npz"
STATE_MAGIC = "LVTSTATE"
STATE_VERSION = 3  # 2: the inputs as a list (ports); 3: the parameters' values
RANGE_SLACK = 1e-12  # relative: modal_model.statespace.parametric.RANGE_SLACK (-40 degC in K)

INSTANTIATED = "instantiated"
INITIALIZATION = "initialization mode"
STEP_COMPLETE = "step complete"
TERMINATED = "terminated"
ERROR = "error"
DIAGNOSIS = (INITIALIZATION, STEP_COMPLETE, TERMINATED, ERROR)


#: The wrapper binaries whose teardown is guarded in this process (by path: each FMU copy has its own).
_GUARDED: set[str] = set()


def guard_wrapper_teardown(identifier: str) -> None:
    """Have every loaded copy of this FMU's wrapper (``<identifier>.so``) release its interpreter handle
    at exit before the C++ runtime destroys it (the module docstring says why); Linux only, once per copy.

    The binary is found in ``/proc/self/maps`` (hosts unpack FMUs wherever they like) and pinned
    (``RTLD_NODELETE``), so the handler's code stays mapped until exit.
    """
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    suffix = f"/{identifier}.so"
    try:
        with open("/proc/self/maps") as maps:
            loaded = {line.split(None, 5)[-1].strip() for line in maps if line.rstrip().endswith(suffix)}
    except OSError:
        return
    register = ctypes.CDLL(None)["__cxa_atexit"]
    register.argtypes = (ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
    register.restype = ctypes.c_int
    for path in sorted(loaded - _GUARDED):
        try:
            wrapper = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_NODELETE | os.RTLD_LOCAL)
            release = ctypes.cast(wrapper["finalizePythonInterpreter"], ctypes.c_void_p)
        except (OSError, AttributeError):  # not pythonfmu's wrapper, or not loaded as a library
            continue
        if register(release, None, None) == 0:
            _GUARDED.add(path)


def coefficient(kind: str, constants, value: float) -> float:
    """The weight of a parameter's term of A (modal_model.statespace.parametric.TunableParameter): the
    value, or for a temperature 1/a_T = 10^(C1 (T - Tref) / (C2 + T - Tref))."""
    if kind == "inverse_wlf_shift":
        c1, c2, reference = constants
        dt = value - reference
        return 10.0 ** (c1 * dt / (c2 + dt))
    return value


def admits(low: float, high: float, value: float) -> bool:
    """Whether `value` lies in [low, high] to RANGE_SLACK."""
    slack = RANGE_SLACK * max(abs(low), abs(high))
    return low - slack <= value <= high + slack


def range_refusal(unit: str, low: float, high: float) -> str:
    """Why a value outside [low, high] is refused, in the native FMU's words."""
    if unit == "K":
        return (
            f"outside the model's range {low:.6g} to {high:.6g} K ({low - 273.15:.6g} to "
            f"{high - 273.15:.6g} degC)"
        )
    return f"outside the model's range {low:.6g} to {high:.6g}{' ' if unit else ''}{unit}"


class TorsionSlave(Fmi2Slave):
    """Co-simulation slave of an lvtorsion state-space model (named inputs and outputs)."""

    author = "lvtorsion"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        guard_wrapper_teardown(type(self).__name__)
        with np.load(f"{self.resources}/{MODEL_FILE}", allow_pickle=False) as data:
            self._matrices = [np.array(data[k], dtype=float) for k in ("A", "B", "C", "D")]
            self._guid = str(data["guid"])
            self._inputs = [str(x) for x in data["input_names"]]
            self._outputs = [str(x) for x in data["output_names"]]
            tunable = "parameter_names" in data.files  # A = A_constant + sum_k f_k(p_k) A_terms[k], C too
            self._parameters = [str(x) for x in data["parameter_names"]] if tunable else []
            self._values: list[float] = []
            self._range = np.zeros((0, 2))
            if tunable:
                self._terms = {
                    k: np.array(data[k], dtype=float)
                    for k in ("A_constant", "A_terms", "C_constant", "C_terms")
                }
                self._units = [str(x) for x in data["parameter_units"]]
                self._kinds = [str(x) for x in data["parameter_kinds"]]
                self._range = np.array(data["parameter_range"], dtype=float)
                self._constants = np.array(data["parameter_constants"], dtype=float)
                self._values = [float(x) for x in data["parameter_start"]]
        self._stepper: ZohStepper | None = None  # built for the parameters' values when first needed
        self._n_inputs, self._n_outputs = len(self._inputs), len(self._outputs)
        self._first_parameter = self._n_inputs + self._n_outputs
        self._output_vrs = list(range(self._n_inputs, self._n_inputs + self._n_outputs))
        self._machine = INSTANTIATED
        self._time = 0.0
        self._u = np.zeros(self._n_inputs)
        self._y: list[float] | None = None  # outputs of the current input and state; None: recompute
        self._describing = False
        # Value references: the inputs 0..m-1, the outputs m..m+n-1, as in the modelDescription.
        # get_real/set_real below serve them directly; the registered variables only describe them to
        # pythonfmu's builder.
        for k, name in enumerate(self._inputs):
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.input,
                    variability=Fmi2Variability.continuous,
                    getter=lambda k=k: float(self._u[k]),
                )
            )
        for k, name in enumerate(self._outputs):
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous,
                    getter=lambda k=k: self._current_outputs()[k],
                )
            )

    def _model(self) -> ZohStepper:
        """The stepper, for the parameters' current values (A and C formed from them)."""
        if self._stepper is None:
            a, b, c, d = self._matrices
            if self._parameters:
                terms = self._terms
                a, c = terms["A_constant"].copy(), terms["C_constant"].copy()
                for k, value in enumerate(self._values):
                    f = coefficient(self._kinds[k], self._constants[k], value)
                    a += f * terms["A_terms"][k]
                    c += f * terms["C_terms"][k]
            self._stepper = ZohStepper(a, b, c, d)
        return self._stepper

    def to_xml(self, model_options=None):
        # pythonfmu's builder reads start values from a fresh instance: not an FMI call, no state check.
        self._describing = True
        try:
            return super().to_xml(model_options or {})
        finally:
            self._describing = False

    # ---- the state machine ----

    def _refuse(self, call: str, detail: str | None = None) -> None:
        """Log fmi2Error for `call` and enter the error state (the most pythonfmu's wrapper lets us do)."""
        reason = detail if detail is not None else f"not allowed in state {self._machine}"
        self.log(f"{call}: {reason}", Fmi2Status.error)
        self._machine = ERROR

    def _allowed(self, call: str, *states: str) -> bool:
        if self._machine in states:
            return True
        self._refuse(call)
        return False

    def setup_experiment(self, start_time: float, stop_time=None, tolerance=None) -> None:
        if not self._allowed("fmi2SetupExperiment", INSTANTIATED):
            return
        if not math.isfinite(start_time):
            self._refuse("fmi2SetupExperiment", "start time is not finite")
        elif stop_time is not None and not stop_time >= start_time:
            self._refuse("fmi2SetupExperiment", "stop time is before the start time")
        else:
            self._time = float(start_time)

    def enter_initialization_mode(self) -> None:
        if self._allowed("fmi2EnterInitializationMode", INSTANTIATED):
            self._machine = INITIALIZATION

    def exit_initialization_mode(self) -> None:
        if self._allowed("fmi2ExitInitializationMode", INITIALIZATION):
            self._machine = STEP_COMPLETE

    def terminate(self) -> None:
        if self._allowed("fmi2Terminate", STEP_COMPLETE):
            self._machine = TERMINATED

    # ---- variables ----

    def _current_outputs(self) -> list[float]:
        if self._y is None:
            self._y = self._model().outputs(self._u).tolist()
        return self._y

    def get_real(self, vrs):
        if self._machine == STEP_COMPLETE and vrs == self._output_vrs:  # fmpy's call, every step
            return self._current_outputs()
        if not self._describing and not self._allowed("fmi2GetReal", *DIAGNOSIS):
            return [math.nan] * len(vrs)
        if self._machine == ERROR:
            return [math.nan] * len(vrs)
        # by value reference: any order (libcosim's)
        values = [*self._u.tolist(), *self._current_outputs(), *self._values]
        try:
            return [values[vr] for vr in vrs]
        except IndexError:
            self._refuse("fmi2GetReal", f"unknown value reference {max(vrs)}")
            return [math.nan] * len(vrs)

    def set_real(self, vrs, values) -> None:
        m = self._n_inputs
        if len(vrs) == 1 and self._machine == STEP_COMPLETE and vrs[0] < m and math.isfinite(values[0]):
            self._u[vrs[0]] = values[0]  # every step
            self._y = None
            return
        if not self._allowed("fmi2SetReal", INSTANTIATED, INITIALIZATION, STEP_COMPLETE):
            return
        for vr, value in zip(vrs, values, strict=True):  # all or nothing: check every value first
            k = vr - self._first_parameter
            if 0 <= k < len(self._parameters):
                if self._parameter_refused(k, value):
                    return
                continue
            if vr >= m:
                self._refuse(
                    "fmi2SetReal",
                    f"value reference {vr} is not an input; inputs are value references 0..{m - 1}",
                )
                return
            if not math.isfinite(value):
                self._refuse("fmi2SetReal", f"input {self._inputs[vr]} = {value} is not finite")
                return
        for vr, value in zip(vrs, values, strict=True):
            if vr < m:
                self._u[vr] = value
            else:
                self._values[vr - self._first_parameter] = float(value)
                self._stepper = None  # at rest still: parameters are set before initialization ends
        if vrs:
            self._y = None

    def _parameter_refused(self, k: int, value: float) -> bool:
        """Refuse (and say so) a parameter value set after initialization or outside its range."""
        name = self._parameters[k]
        if self._machine not in (INSTANTIATED, INITIALIZATION):
            detail = f"parameter {name} has variability fixed: set it before initialization mode ends"
        elif not math.isfinite(value):
            detail = f"parameter {name} = {value:.15g} refused: not finite"
        elif not admits(*self._range[k], value):
            why = range_refusal(self._units[k], *self._range[k])
            detail = f"parameter {name} = {value:.15g} refused: {why}"
        else:
            return False
        self._refuse("fmi2SetReal", detail)
        return True

    def _no_such_variables(self, call: str, vrs) -> None:
        if vrs:
            self._refuse(call, "this FMU has Real variables only")

    def get_integer(self, vrs):
        self._no_such_variables("fmi2GetInteger", vrs)
        return [0] * len(vrs)

    def get_boolean(self, vrs):
        self._no_such_variables("fmi2GetBoolean", vrs)
        return [False] * len(vrs)

    def get_string(self, vrs):
        self._no_such_variables("fmi2GetString", vrs)
        return [""] * len(vrs)

    def set_integer(self, vrs, values) -> None:
        self._no_such_variables("fmi2SetInteger", vrs)

    def set_boolean(self, vrs, values) -> None:
        self._no_such_variables("fmi2SetBoolean", vrs)

    def set_string(self, vrs, values) -> None:
        self._no_such_variables("fmi2SetString", vrs)

    # ---- stepping ----

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self._machine != STEP_COMPLETE:
            self._refuse("fmi2DoStep")
            return False
        if not (math.isfinite(step_size) and step_size > 0.0 and math.isfinite(current_time)):
            self._refuse(
                "fmi2DoStep",
                f"communication step {step_size} s at t = {current_time} s must be finite and > 0",
            )
            return False
        self._model().step(self._u, step_size)
        self._time = current_time + step_size
        self._y = None
        return True

    # ---- FMU state: everything, with a header that names the model ----

    def _get_fmu_state(self) -> dict:
        return {
            "magic": STATE_MAGIC,
            "version": STATE_VERSION,
            "guid": self._guid,
            "machine": self._machine,
            "time": self._time,
            "input": self._u.tolist(),
            "parameters": list(self._values),
            "stepper": self._model().state(),
        }

    def _set_fmu_state(self, state: dict) -> None:
        header = (state.get("magic"), state.get("version"), state.get("guid"))
        if header != (STATE_MAGIC, STATE_VERSION, self._guid):
            self._refuse("fmi2SetFMUstate", "the state belongs to another model (GUID or version differ)")
            return
        # The native FMU's check of a deserialized state: one known machine state, finite values of the
        # right count (a state edited after serialization, or cut short).
        values, inputs, tuned = state.get("stepper"), state.get("input"), state.get("parameters")
        lists = all(isinstance(v, list) for v in (values, inputs, tuned))
        numbers = [state.get("time"), *(values + inputs + tuned if lists else [None])]
        if (
            state.get("machine") not in (INSTANTIATED, *DIAGNOSIS)
            or not lists
            or len(inputs) != self._n_inputs
            or len(tuned) != len(self._parameters)
            or not all(isinstance(v, int | float) and math.isfinite(v) for v in numbers)
            or any(not admits(lo, hi, v) for v, (lo, hi) in zip(tuned, self._range, strict=True))
        ):
            self._refuse("fmi2SetFMUstate", "the state is corrupt (machine state or values)")
            return
        if tuned != self._values:
            self._values = [float(v) for v in tuned]
            self._stepper = None  # the state's coordinates are those of its parameters' model
        if len(values) != len(self._model().state()):
            self._refuse("fmi2SetFMUstate", "the state is corrupt (machine state or values)")
            return
        self._model().set_state(values)
        self._machine = state["machine"]
        self._time = float(state["time"])
        self._u = np.array(inputs, dtype=float)
        self._y = None

    @staticmethod
    def _fmu_state_from_bytes(state: bytes) -> dict:
        # Bytes that are not a state of ours must reach _set_fmu_state as a refusal, not as an exception
        # (which the wrapper would make fatal).
        try:
            loaded = json.loads(state.decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            return {}
        return loaded if isinstance(loaded, dict) else {}
