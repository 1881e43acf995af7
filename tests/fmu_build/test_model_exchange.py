"""Ports in both backends; the native FMU's Model Exchange interface and its directional derivatives."""

from __future__ import annotations

import ctypes

import control
import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

from modal_model import load_case
from tests.helpers import logging_callbacks

from .conftest import PORT_OPTIONS

#: CVode's relative tolerance: the modes' coordinates are scaled by their outputs, so it bounds them.
RTOL = 1e-10


def _pointer(array: np.ndarray):
    return array.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _inputs(t: np.ndarray) -> np.ndarray:
    """Two different torques [N*m]: a chug-like burst at the booster, a slower sine at roll control."""
    return np.stack([6e4 * np.sin(2 * np.pi * 40 * t) * (t < 0.2), 2e3 * np.sin(2 * np.pi * 7 * t)])


@pytest.mark.parametrize("backend", ["pythonfmu", "native"])
def test_ported_fmus_equal_the_state_space(ported_fmus, backend):
    """Both inputs driven with different signals through the FMI calls a host makes (set inputs, read
    outputs, step): every output equals control.forced_response of the ZOH model to 1e-9 of its peak."""
    path, model = ported_fmus[backend]
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    inputs, outputs = list(model.input_units), list(model.output_units)
    assert [vr[n] for n in inputs + outputs] == list(range(len(inputs) + len(outputs)))
    h = 1e-3
    t = np.arange(0.0, 0.4, h)
    u = _inputs(t)
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.coSimulation.modelIdentifier
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    y = []
    for k, tk in enumerate(t):
        fmu.setReal([vr[n] for n in inputs], list(u[:, k]))
        y.append(fmu.getReal([vr[n] for n in outputs]))
        fmu.doStep(tk, h)
    fmu.terminate()
    fmu.freeInstance()
    y = np.array(y).T
    reference = control.forced_response(control.c2d(model.ss, h, "zoh"), T=t, U=u).outputs
    for i, name in enumerate(outputs):
        scale = np.abs(reference[i]).max()
        assert np.abs(y[i] - reference[i]).max() <= 1e-9 * scale, name
    # the two inputs act differently: the roll-control torque moves the gyro far more, per N*m
    only_roll = control.forced_response(control.c2d(model.ss, h, "zoh"), T=t, U=u * [[0.0], [1.0]]).outputs
    gyro = outputs.index("gyro_rate")
    assert np.abs(only_roll[gyro]).max() > 0.01 * np.abs(reference[gyro]).max()


def _me_run(path, stop, u, outputs):
    signal = np.zeros(2, dtype=[("time", "f8"), ("booster_torque", "f8"), ("roll_control_torque", "f8")])
    signal["time"] = [0.0, stop]
    signal["booster_torque"], signal["roll_control_torque"] = u
    kw = dict(stop_time=stop, output_interval=1e-3, input=signal, output=outputs)
    me = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", relative_tolerance=RTOL, **kw)
    cs = fmpy.simulate_fmu(str(path), fmi_type="CoSimulation", **kw)
    return me, cs


def test_model_exchange_equals_co_simulation(ported_fmus):
    """fmpy's CVode (relative tolerance 1e-10) on the Model Exchange interface against the exact
    co-simulation steps, constant torques on both inputs (so that fmpy's input interpolation does not
    matter): every output within 1e-7 of its peak, the rigid roll's growing angle included (measured 7.3e-9;
    2.9e-7 at 1e-8. Before the modal coordinates were scaled by their outputs, the accelerations' 3.7 kHz
    modes had coordinates below the absolute tolerance: 1.2e-5 at 1e-10, 5.9e-8 at 1e-12)."""
    path, model = ported_fmus["native"]
    outputs = list(model.output_units)
    me, cs = _me_run(path, 0.3, (3e4, -2e3), outputs)
    assert me["time"].size == cs["time"].size == 301
    for name in outputs:
        scale = np.abs(cs[name]).max()
        assert np.abs(me[name] - cs[name]).max() <= 1e-7 * scale, name


def test_a_held_input_given_as_steps_equals_the_exact_zero_order_hold(ported_fmus):
    """Both inputs sampled every 1 ms and held, given to fmpy as explicit steps (two rows at each sample's
    time: an input event, where fmpy restarts CVode, as docs/FMU.md advises): Model Exchange under CVode
    (1e-10) equals control.forced_response of the ZOH model at every sample, every output within 1e-7 of
    its peak (measured 1.5e-9; 1.4e-7 at 1e-8). Given as plain samples fmpy holds each one without telling
    CVode, whose error test then fails at this tolerance."""
    path, model = ported_fmus["native"]
    outputs = list(model.output_units)
    h = 1e-3
    t = np.arange(0.0, 0.06 + h / 2, h)
    u = _inputs(t)
    fields = [("time", "f8"), ("booster_torque", "f8"), ("roll_control_torque", "f8")]
    steps = np.zeros(2 * t.size - 1, dtype=fields)
    steps["time"] = np.repeat(t, 2)[1:]
    steps["booster_torque"], steps["roll_control_torque"] = np.repeat(u, 2, axis=1)[:, :-1]
    me = fmpy.simulate_fmu(
        str(path), fmi_type="ModelExchange", solver="CVode", relative_tolerance=RTOL, stop_time=t[-1],
        output_interval=h, input=steps, output=outputs, record_events=False,
    )  # fmt: skip
    np.testing.assert_allclose(me["time"], t, rtol=0.0, atol=1e-12)
    reference = control.forced_response(control.c2d(model.ss, h, "zoh"), T=t, U=u).outputs
    for i, name in enumerate(outputs):
        scale = np.abs(reference[i]).max()
        assert np.abs(me[name] - reference[i]).max() <= 1e-7 * scale, name


class Model:
    """A low-level Model Exchange instance of the native FMU, initialized into event mode."""

    def __init__(self, path):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Model(
            guid=self.md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=self.md.modelExchange.modelIdentifier,
            instanceName="me",
        )
        self.messages = []
        self._callbacks = logging_callbacks(self.messages)
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.nx = len(self.md.derivatives)

    def derivatives(self):
        dx = np.zeros(self.nx)
        self.fmu.getDerivatives(_pointer(dx), self.nx)
        return dx

    def set_states(self, x):
        x = np.ascontiguousarray(x, dtype=float)
        self.fmu.setContinuousStates(_pointer(x), self.nx)


def test_directional_derivatives_are_the_exact_jacobian(ported_fmus):
    """J = [A B; C D] from fmi2GetDirectionalDerivative with unit seeds, in the FMU's modal states:
    (1) it is the model's own change, dx and y at a random state and input minus at a second one, to 1e-12;
    (2) D is the state space's D exactly; (3) its transfer function C (sI - A)^-1 B + D equals the state
    space's (python-control, the balanced physical states) to 1e-9, every output and input; (4) A has the
    state space's eigenvalues."""
    path, model = ported_fmus["native"]
    me = Model(path)
    me.fmu.enterContinuousTimeMode()
    inputs = [me.vr[n] for n in model.input_units]
    outputs = [me.vr[n] for n in model.output_units]
    states = [u.variable.valueReference for u in me.md.derivatives]  # the derivatives, in state order
    state_vrs = [u.variable.derivative.valueReference for u in me.md.derivatives]
    unknowns, knowns = states + outputs, state_vrs + inputs
    jac = np.array([me.fmu.getDirectionalDerivative(unknowns, [k], [1.0]) for k in knowns]).T
    nx, nu = len(states), len(inputs)
    a, b, c, d = jac[:nx, :nx], jac[:nx, nx:], jac[nx:, :nx], jac[nx:, nx:]
    rng = np.random.default_rng(3)
    pairs = [(rng.normal(size=nx), rng.normal(size=nu) * 1e3) for _ in range(2)]
    values = []
    for x, u in pairs:
        me.set_states(x)
        me.fmu.setReal(inputs, list(u))
        values.append(np.concatenate([me.derivatives(), me.fmu.getReal(outputs)]))
    change = values[0] - values[1]
    expected = jac @ np.concatenate([pairs[0][0] - pairs[1][0], pairs[0][1] - pairs[1][1]])
    np.testing.assert_allclose(change, expected, rtol=1e-12, atol=1e-12 * np.abs(change).max())
    np.testing.assert_array_equal(d, np.asarray(model.ss.D))
    w = 2 * np.pi * np.array([5.0, 36.0, 47.0, 120.0])
    reference = np.asarray(control.frequency_response(model.ss, w).complex)
    ours = np.stack([c @ np.linalg.solve(1j * wk * np.eye(nx) - a, b) + d for wk in w], axis=-1)
    scale = np.abs(reference).max(axis=2, keepdims=True)
    assert np.abs(ours - reference).max(initial=0.0, where=scale > 0) <= 1e-9 * scale.max()
    for i in range(reference.shape[0]):
        for j in range(nu):
            if scale[i, j, 0] > 0:
                assert np.abs(ours[i, j] - reference[i, j]).max() <= 1e-9 * scale[i, j, 0], (i, j)
    lam = np.sort_complex(np.linalg.eigvals(a))
    ref = np.sort_complex(np.linalg.eigvals(np.asarray(model.ss.A)))
    np.testing.assert_allclose(lam, ref, rtol=1e-8, atol=1e-6)
    me.fmu.terminate()
    me.fmu.freeInstance()


ERROR = 3


def _raw(m, name, *args):
    """A call fmpy's FMU2Model does not bind (a co-simulation function), straight into the binary."""
    function = getattr(m.fmu.dll, name)
    function.restype = ctypes.c_int
    return function(ctypes.c_void_p(m.fmu.component), *args)


MISUSE = [
    ("fmi2DoStep", lambda m: _raw(m, "fmi2DoStep", ctypes.c_double(0.0), ctypes.c_double(1e-3), 0)),
    ("fmi2SetContinuousStates: not allowed in state event mode", lambda m: m.set_states(np.zeros(m.nx))),
    ("fmi2CompletedIntegratorStep: not allowed", lambda m: m.fmu.completedIntegratorStep()),
    (
        "fmi2SetRealInputDerivatives",
        lambda m: _raw(
            m,
            "fmi2SetRealInputDerivatives",
            (ctypes.c_uint * 1)(0),
            ctypes.c_size_t(1),
            (ctypes.c_int * 1)(1),
            (ctypes.c_double * 1)(1.0),
        ),
    ),
    ("wrong number of states", lambda m: m.fmu.getDerivatives(_pointer(np.zeros(m.nx + 1)), m.nx + 1)),
    ("not finite", lambda m: m.fmu.setTime(float("nan"))),
    ("initial states are set before", lambda m: m.fmu.setReal([m.vr["modal.rigid0.position"]], [1.0])),
    ("no event indicators", lambda m: _raw(m, "fmi2GetEventIndicators", None, ctypes.c_size_t(1))),
]


@pytest.mark.parametrize(("fragment", "misuse"), MISUSE, ids=[f for f, _ in MISUSE])
def test_model_exchange_state_machine(ported_fmus, fragment, misuse):
    """Each misuse in event mode: fmi2Error with a message naming the call, then the error state (no
    continuous-time mode), then fmi2Reset and a good start again."""
    path, _ = ported_fmus["native"]
    me = Model(path)
    log = me.messages
    try:
        status = misuse(me)
    except FMICallException as exc:
        status = exc.status
    assert status == ERROR
    assert any(fragment.split(":")[0] in line for line in log), log
    with pytest.raises(FMICallException):
        me.fmu.enterContinuousTimeMode()
    me.fmu.reset()
    me.fmu.setupExperiment(startTime=0.0)
    me.fmu.enterInitializationMode()
    me.fmu.exitInitializationMode()
    me.fmu.enterContinuousTimeMode()
    assert np.isfinite(me.derivatives()).all()
    me.fmu.terminate()
    me.fmu.freeInstance()


def test_model_exchange_states_round_trip_through_fmu_state(ported_fmus):
    """fmi2GetFMUstate in continuous-time mode, other states, fmi2SetFMUstate: the old states, derivatives."""
    path, _ = ported_fmus["native"]
    me = Model(path)
    me.fmu.enterContinuousTimeMode()
    me.set_states(np.linspace(-1.0, 1.0, me.nx))
    me.fmu.setReal([0], [1e4])
    before = me.derivatives()
    saved = me.fmu.getFMUstate()
    me.set_states(np.zeros(me.nx))
    me.fmu.setFMUstate(saved)
    np.testing.assert_array_equal(me.derivatives(), before)
    x = np.zeros(me.nx)
    me.fmu.getContinuousStates(_pointer(x), me.nx)
    np.testing.assert_array_equal(x, np.linspace(-1.0, 1.0, me.nx))
    me.fmu.freeFMUstate(saved)
    me.fmu.terminate()
    me.fmu.freeInstance()


def test_pythonfmu_stays_co_simulation(ported_fmus):
    md = read_model_description(str(ported_fmus["pythonfmu"][0]))
    assert md.modelExchange is None and not md.derivatives
    assert load_case("atlas-fire").with_ports(*PORT_OPTIONS).signals.input_ports
