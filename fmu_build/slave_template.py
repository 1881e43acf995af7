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
STATE_VERSION = 2  # 2: the inputs as a list (ports)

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


class TorsionSlave(Fmi2Slave):
    """Co-simulation slave of an lvtorsion state-space model (named inputs and outputs)."""

    author = "lvtorsion"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        guard_wrapper_teardown(type(self).__name__)
        with np.load(f"{self.resources}/{MODEL_FILE}", allow_pickle=False) as data:
            matrices = [np.array(data[k], dtype=float) for k in ("A", "B", "C", "D")]
            self._guid = str(data["guid"])
            self._inputs = [str(x) for x in data["input_names"]]
            self._outputs = [str(x) for x in data["output_names"]]
        self._stepper = ZohStepper(*matrices)
        self._n_inputs, self._n_outputs = len(self._inputs), len(self._outputs)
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
            self._y = self._stepper.outputs(self._u).tolist()
        return self._y

    def get_real(self, vrs):
        if self._machine == STEP_COMPLETE and vrs == self._output_vrs:  # fmpy's call, every step
            return self._current_outputs()
        if not self._describing and not self._allowed("fmi2GetReal", *DIAGNOSIS):
            return [math.nan] * len(vrs)
        if self._machine == ERROR:
            return [math.nan] * len(vrs)
        values = [*self._u.tolist(), *self._current_outputs()]  # by value reference: any order (libcosim's)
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
            self._u[vr] = value
        if vrs:
            self._y = None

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
        self._stepper.step(self._u, step_size)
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
            "stepper": self._stepper.state(),
        }

    def _set_fmu_state(self, state: dict) -> None:
        header = (state.get("magic"), state.get("version"), state.get("guid"))
        if header != (STATE_MAGIC, STATE_VERSION, self._guid):
            self._refuse("fmi2SetFMUstate", "the state belongs to another model (GUID or version differ)")
            return
        # The native FMU's check of a deserialized state: one known machine state, finite values of the
        # right count (a state edited after serialization, or cut short).
        values, inputs = state.get("stepper"), state.get("input")
        lists = isinstance(values, list) and isinstance(inputs, list)
        numbers = [state.get("time"), *(values + inputs if lists else [None])]
        if (
            state.get("machine") not in (INSTANTIATED, *DIAGNOSIS)
            or not lists
            or len(values) != len(self._stepper.state())
            or len(inputs) != self._n_inputs
            or not all(isinstance(v, int | float) and math.isfinite(v) for v in numbers)
        ):
            self._refuse("fmi2SetFMUstate", "the state is corrupt (machine state or values)")
            return
        self._stepper.set_state(values)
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
