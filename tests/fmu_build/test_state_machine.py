"""The FMI 2.0 co-simulation state machine of both backends: forbidden calls, refused values, FMU state.

The native FMU returns fmi2Error for every forbidden call. pythonfmu's C wrapper decides the pythonfmu FMU's
return codes (fmi2OK for everything but fmi2DoStep, whose refusal is fmi2Discard; a Python exception would
be fmi2Fatal and destroy the instance): there the same refusal shows as the same logged message, no effect,
and the error state, in which every later step is refused (docs/FMU.md).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from tests.helpers import Slave, chug

OK, DISCARD, ERROR = 0, 2, 3
#: What a refused call returns: (fmi2DoStep, every other call).
REFUSED = {"native": (ERROR, ERROR), "pythonfmu": (DISCARD, OK)}
BACKENDS = ("native", "pythonfmu")


def status(call, *args) -> int:
    """The FMI status of a call (fmpy raises on fmi2Discard and worse)."""
    try:
        call(*args)
    except FMICallException as exc:
        return exc.status
    return OK


@pytest.fixture
def fmus(request, atlas_fmus, native_fmus):
    """(backend, assumption -> (FMU path, model))."""
    return request.param, {"pythonfmu": atlas_fmus, "native": native_fmus}[request.param]


# (what the host does wrong, the message fragment, whether the call is a step, whether the FMU is started)
MISUSE = [
    (lambda f: f.doStep(0.0, 1e-3), "fmi2DoStep: not allowed in state instantiated", True, False),
    (
        lambda f: f.exitInitializationMode(),
        "fmi2ExitInitializationMode: not allowed in state instantiated",
        False,
        False,
    ),
    (lambda f: f.terminate(), "fmi2Terminate: not allowed in state instantiated", False, False),
    (lambda f: f.getReal([1]), "fmi2GetReal: not allowed in state instantiated", False, False),
    (lambda f: f.setReal([3], [1.0]), "is not an input", False, True),  # an output
    (lambda f: f.setReal([999], [1.0]), "is not an input", False, True),  # no such variable
    (lambda f: f.doStep(0.0, -1e-3), "must be finite and > 0", True, True),  # a negative step
    (lambda f: f.doStep(0.0, 0.0), "must be finite and > 0", True, True),
    (lambda f: f.doStep(0.0, math.nan), "must be finite and > 0", True, True),
    (lambda f: f.setReal([0], [math.nan]), "is not finite", False, True),  # refused when it arrives
    (lambda f: f.setReal([0], [-math.inf]), "is not finite", False, True),
    (
        lambda f: f.setupExperiment(startTime=0.0),
        "fmi2SetupExperiment: not allowed in state step complete",
        False,
        True,
    ),
    (
        lambda f: f.enterInitializationMode(),
        "fmi2EnterInitializationMode: not allowed in state step complete",
        False,
        True,
    ),
    (
        lambda f: f.exitInitializationMode(),
        "fmi2ExitInitializationMode: not allowed in state step complete",
        False,
        True,
    ),
    (lambda f: f.getInteger([0]), "fmi2GetInteger: this FMU has Real variables only", False, True),
    (lambda f: f.setBoolean([0], [True]), "fmi2SetBoolean: this FMU has Real variables only", False, True),
]


@pytest.mark.parametrize("fmus", BACKENDS, indirect=True)
@pytest.mark.parametrize(("call", "fragment", "is_step", "started"), MISUSE)
def test_a_forbidden_call_is_refused_logged_and_enters_the_error_state(
    fmus, call, fragment, is_step, started
):
    backend, fmus = fmus
    refused_step, refused_call = REFUSED[backend]
    probe = Slave(fmus["rigid"][0], start=started)
    assert status(call, probe.fmu) == (refused_step if is_step else refused_call)
    assert any(fragment in m for m in probe.messages), (fragment, probe.messages)
    # The error state holds until fmi2Reset: no step, whatever the host does next.
    status(probe.fmu.setReal, [0], [1.0])
    assert status(probe.fmu.doStep, 0.0, 1e-3) == refused_step
    assert any("not allowed in state error" in m for m in probe.messages), probe.messages
    probe.fmu.reset()
    probe.start()
    assert np.isfinite(probe.run(0.0, [1.0, 2.0], 1e-3)).all()  # usable again after fmi2Reset
    probe.close()


@pytest.mark.parametrize("fmus", BACKENDS, indirect=True)
def test_the_terminated_instance_takes_no_step_and_no_input(fmus):
    backend, fmus = fmus
    refused_step, refused_call = REFUSED[backend]
    probe = Slave(fmus["rigid"][0])
    probe.run(0.0, [1.0], 1e-3)
    probe.fmu.terminate()
    assert status(probe.fmu.getReal, [1]) == OK  # diagnosis stays allowed
    assert status(probe.fmu.doStep, 1e-3, 1e-3) == refused_step
    assert any("fmi2DoStep: not allowed in state terminated" in m for m in probe.messages)
    probe.fmu.freeInstance()
    probe = Slave(fmus["rigid"][0])
    probe.fmu.terminate()
    assert status(probe.fmu.setReal, [0], [1.0]) == refused_call
    assert any("fmi2SetReal: not allowed in state terminated" in m for m in probe.messages)
    probe.fmu.freeInstance()


@pytest.mark.parametrize("fmus", BACKENDS, indirect=True)
def test_a_refused_input_keeps_the_previous_one(fmus):
    """A NaN never reaches the state. Native: the input reads back as before. pythonfmu: in the error state
    every variable reads NaN (the host got fmi2OK, so the values must say it), and the FMU state still holds
    the previous input."""
    backend, fmus = fmus
    probe = Slave(fmus["elastic"][0])
    probe.run(0.0, [5e4], 1e-3)
    status(probe.fmu.setReal, [0], [math.nan])
    if backend == "native":
        assert probe.fmu.getReal([0]) == [5e4]
    else:
        assert np.isnan(probe.fmu.getReal([0, 1, 2])).all()
        assert json.loads(bytes(probe.fmu.serializeFMUstate(probe.fmu.getFMUstate())))["input"] == [5e4]
    probe.fmu.freeInstance()


@pytest.mark.parametrize("fmus", BACKENDS, indirect=True)
def test_state_restore_brings_back_the_machine_state(fmus):
    """A state saved in step complete and restored after fmi2Terminate lets the host step again, in both
    backends; the saved time comes back too (native: fmi2GetRealStatus(fmi2LastSuccessfulTime))."""
    backend, fmus = fmus
    h = 1e-3
    u = chug(np.arange(0.0, 0.1, h))
    probe = Slave(fmus["viscoelastic"][0])
    probe.run(0.0, u[:50], h)
    saved = probe.fmu.getFMUstate()
    first = probe.run(0.05, u[50:], h)
    probe.fmu.terminate()
    probe.fmu.setFMUstate(saved)
    if backend == "native":
        assert probe.fmu.getRealStatus(2) == pytest.approx(0.05, abs=1e-12)  # fmi2LastSuccessfulTime
    np.testing.assert_array_equal(probe.run(0.05, u[50:], h), first)
    probe.fmu.freeFMUstate(saved)
    probe.close()


@pytest.mark.parametrize("fmus", BACKENDS, indirect=True)
def test_a_serialized_state_of_another_model_is_refused(fmus):
    """The elastic and viscoelastic models have the same number of states (so the same state size): the
    header's GUID tells them apart. Native refuses it at fmi2DeSerializeFMUstate; pythonfmu's wrapper
    deserializes without asking, so the Python side refuses it at fmi2SetFMUstate."""
    backend, fmus = fmus
    a, b = Slave(fmus["elastic"][0]), Slave(fmus["viscoelastic"][0])
    a.run(0.0, [1e5, 1e5], 1e-3)
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    if backend == "native":
        assert len(blob) == len(b.fmu.serializeFMUstate(b.fmu.getFMUstate()))
        assert status(b.fmu.deSerializeFMUstate, blob) == ERROR
    else:
        before = b.run(0.0, [2e5], 1e-3)
        b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
        assert np.isnan(b.fmu.getReal([1])[0]) and not np.isnan(before).any()
        assert status(b.fmu.deSerializeFMUstate, b"not a state") == OK  # refused when it is set
    assert any("belongs to another model" in m for m in b.messages), b.messages
    a.close()
    b.fmu.freeInstance()


@pytest.mark.parametrize("fmus", BACKENDS, indirect=True)
def test_logging_honours_logging_on_and_the_categories(fmus):
    path = fmus[1]["rigid"][0]
    quiet = Slave(path, logging=False)
    status(quiet.fmu.doStep, 0.0, -1.0)
    assert quiet.messages == []
    quiet.fmu.freeInstance()
    loud = Slave(path, logging=False)
    loud.fmu.setDebugLogging(True, ["logStatusError"])  # the one category both declare
    status(loud.fmu.doStep, 0.0, -1.0)
    assert any("must be finite and > 0" in m for m in loud.messages)
    loud.fmu.freeInstance()


def test_native_refuses_an_undeclared_log_category(native_fmus):
    """pythonfmu's wrapper accepts any category list without asking the Python side (docs/FMU.md)."""
    probe = Slave(native_fmus["rigid"][0])
    assert status(probe.fmu.setDebugLogging, True, ["logNonsense"]) == ERROR
    assert any("unknown log category" in m for m in probe.messages)
    probe.fmu.freeInstance()


@pytest.mark.parametrize("fmus", BACKENDS, indirect=True)
def test_a_corrupted_serialized_state_is_refused(fmus):
    """A state of this very model with a value made NaN after serialization: native refuses it at
    fmi2DeSerializeFMUstate, pythonfmu (whose wrapper deserializes without asking) at fmi2SetFMUstate."""
    import struct

    backend, fmus = fmus
    probe = Slave(fmus["elastic"][0])
    probe.run(0.0, [1e5], 1e-3)
    blob = bytearray(probe.fmu.serializeFMUstate(probe.fmu.getFMUstate()))
    if backend == "native":
        blob[-8:] = struct.pack("d", math.nan)  # the last double of the model's state block
        assert status(probe.fmu.deSerializeFMUstate, bytes(blob)) == ERROR
    else:
        state = json.loads(bytes(blob))
        state["stepper"][-1] = math.nan
        probe.fmu.setFMUstate(probe.fmu.deSerializeFMUstate(json.dumps(state).encode()))
        assert np.isnan(probe.fmu.getReal([1])[0])  # the error state
    assert any("the state is corrupt" in m for m in probe.messages), probe.messages
    probe.fmu.freeInstance()
