"""The native FMU as FMI 3.0: the same variables and numbers as FMI 2.0, its own state machine calls."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from fmu_build.builder import build_fmu

ERROR = 3


def _key(md):
    return [
        (v.name, v.valueReference, v.causality, v.unit, v.description)
        for v in md.modelVariables
        if v.causality != "independent"
    ]


def test_fmi3_validates_with_the_fmi2_variables(fmi3_fmus):
    assert validate_fmu(str(fmi3_fmus[3])) == []
    v2, v3 = (read_model_description(str(fmi3_fmus[k])) for k in (2, 3))
    assert v3.fmiVersion == "3.0" and v3.modelExchange and v3.coSimulation
    assert _key(v3) == _key(v2)
    (time,) = [v for v in v3.modelVariables if v.causality == "independent"]
    assert time.name == "time" and time.valueReference == len(v2.modelVariables)
    assert len(v3.derivatives) == len(v2.derivatives)
    assert [u.variable.name for u in v3.outputs] == [u.variable.name for u in v2.outputs]


def _signal(t, constant=False):
    s = np.zeros(t.size, dtype=[("time", "f8"), ("booster_torque", "f8"), ("roll_control_torque", "f8")])
    s["time"] = t
    s["booster_torque"] = 5e4 if constant else 5e4 * np.sin(2 * np.pi * 40 * t) * (t < 0.15)
    s["roll_control_torque"] = -1e3 if constant else 1e3 * np.cos(2 * np.pi * 6 * t)
    return s


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
def test_fmi3_output_equals_fmi2_output(fmi3_fmus, interface):
    """fmpy runs both versions the same way (co-simulation: a 40 Hz burst and a 6 Hz sine, held; Model
    Exchange: CVode at 1e-10 with constant torques): every output equal to 1e-12 of its peak."""
    t = np.arange(0.0, 0.3, 1e-3)
    me = interface == "ModelExchange"
    kw = {"solver": "CVode", "relative_tolerance": 1e-10} if me else {}
    md = read_model_description(str(fmi3_fmus[2]))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    runs = [
        simulate_fmu(
            str(fmi3_fmus[k]),
            fmi_type=interface,
            stop_time=0.299,
            output_interval=1e-3,
            input=_signal(t, constant=me),
            output=outputs,
            **kw,
        )
        for k in (2, 3)
    ]
    for name in outputs:
        scale = np.abs(runs[0][name]).max()
        assert scale > 0 and np.abs(runs[1][name] - runs[0][name]).max() <= 1e-12 * scale, name


class Slave3:
    def __init__(self, path, kind=FMU3Slave, **instantiate):
        self.md = read_model_description(str(path))
        self.messages = []
        self.fmu = kind(
            guid=self.md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="v3",
        )
        log = lambda env, status, category, message: self.messages.append(message.decode())  # noqa: E731
        self.fmu.instantiate(loggingOn=True, logMessage=log, **instantiate)

    def start(self):
        self.fmu.enterInitializationMode(startTime=0.0)
        self.fmu.exitInitializationMode()


def _status(call, *args):
    try:
        call(*args)
    except FMICallException as exc:
        return exc.status
    return 0


MISUSE = [
    ("fmi3DoStep: not allowed in state instantiated", False, lambda f: f.doStep(0.0, 1e-3)),
    ("fmi3GetFloat64: not allowed in state instantiated", False, lambda f: f.getFloat64([1])),
    ("is not finite", True, lambda f: f.setFloat64([0], [float("nan")])),
    ("is not an input", True, lambda f: f.setFloat64([5], [1.0])),
    ("must be finite and > 0", True, lambda f: f.doStep(0.0, -1e-3)),
    ("no structural parameters", True, lambda f: f.enterConfigurationMode()),
    ("no event mode", True, lambda f: f.enterStepMode()),
    ("fmi3EnterEventMode: not allowed in state step mode", True, lambda f: f.enterEventMode()),
    ("this FMU has Float64 variables only", True, lambda f: f.getInt32([0])),
    ("adjoint derivatives are not provided", True, lambda f: f.getAdjointDerivative([5], [0], [1.0])),
]


@pytest.mark.parametrize(("fragment", "started", "misuse"), MISUSE, ids=[m[0] for m in MISUSE])
def test_fmi3_state_machine(fmi3_fmus, fragment, started, misuse):
    """Refused with fmi3Error and a message naming the call; then the error state (no step); fmi3Reset and
    a good run after it."""
    probe = Slave3(fmi3_fmus[3])
    if started:
        probe.start()
    assert _status(misuse, probe.fmu) == ERROR
    assert any(fragment in line for line in probe.messages), probe.messages
    assert _status(probe.fmu.doStep, 0.0, 1e-3) == ERROR
    probe.fmu.reset()
    probe.start()
    probe.fmu.setFloat64([0], [1e4])
    probe.fmu.doStep(0.0, 1e-3)
    assert np.isfinite(probe.fmu.getFloat64([5])).all()
    probe.fmu.terminate()
    probe.fmu.freeInstance()


def test_fmi3_refuses_what_it_does_not_offer_at_instantiation(fmi3_fmus):
    md = read_model_description(str(fmi3_fmus[3]))
    wrong = FMU3Slave(
        guid="{not-this-model}",
        unzipDirectory=extract(str(fmi3_fmus[3])),
        modelIdentifier=md.coSimulation.modelIdentifier,
    )
    with pytest.raises(Exception, match="instantiate"):
        wrong.instantiate()
    with pytest.raises(Exception, match="instantiate"):
        Slave3(fmi3_fmus[3], eventModeUsed=True)


def test_fmi3_state_serialization_and_directional_derivatives(fmi3_fmus):
    """A serialized state restores the run exactly; directional derivatives equal the FMI 2.0 FMU's."""
    probe = Slave3(fmi3_fmus[3])
    probe.start()
    out = [v.valueReference for v in probe.md.modelVariables if v.causality == "output"]
    states = [u.variable.derivative.valueReference for u in probe.md.derivatives]
    h = 1e-3
    for k in range(50):
        probe.fmu.setFloat64([0, 1], [5e4 * np.sin(0.25 * k), 1e3])
        probe.fmu.doStep(k * h, h)
    blob = probe.fmu.serializeFMUState(probe.fmu.getFMUState())
    probe.fmu.doStep(50 * h, h)
    first = probe.fmu.getFloat64(out)
    probe.fmu.setFMUState(probe.fmu.deserializeFMUState(blob))
    probe.fmu.doStep(50 * h, h)
    assert probe.fmu.getFloat64(out) == first
    knowns = [0, 1, states[0], states[-1]]  # both inputs, two states
    jac3 = [probe.fmu.getDirectionalDerivative(out, [k], [1.0]) for k in knowns]
    from tests.fmu_build.test_model_exchange import Model

    me2 = Model(fmi3_fmus[2])
    jac2 = [me2.fmu.getDirectionalDerivative(out, [k], [1.0]) for k in knowns]
    np.testing.assert_array_equal(jac3, jac2)
    assert np.abs(jac2).max() > 0


def test_fmi3_model_exchange_counts(fmi3_fmus):
    md = read_model_description(str(fmi3_fmus[3]))
    model = FMU3Model(
        guid=md.guid,
        unzipDirectory=extract(str(fmi3_fmus[3])),
        modelIdentifier=md.modelExchange.modelIdentifier,
    )
    model.instantiate()
    model.enterInitializationMode(startTime=0.0)
    model.exitInitializationMode()
    assert model.getNumberOfContinuousStates() == len(md.derivatives)
    assert model.getNumberOfEventIndicators() == 0
    model.terminate()
    model.freeInstance()


def test_pythonfmu_cannot_write_fmi3(ported_fmus, tmp_path):
    from modal_model import InputError

    with pytest.raises(InputError, match="native backend"):
        build_fmu(ported_fmus["pythonfmu"][1], tmp_path / "x.fmu", fmi_version=3)
