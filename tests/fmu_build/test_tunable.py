"""FMUs with temperature as a parameter: one model over a range, both backends, FMI 2.0 and 3.0, checked
against the full model built at held-out temperatures (not against the reduced matrices they carry)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from fmu_build.builder import build_fmu, read_provenance
from modal_model import load_case
from modal_model.models import full_torsion_model, torsion_model
from modal_model.tunable import parametric_model
from tests.helpers import Slave

LOW, HIGH = 273.15, 313.15  # 0..40 degC: a small model, quick to train
H = 5e-4
OUTPUTS = ("attach_angle", "attach_accel", "propellant_interface_torque")


def _chug(t: np.ndarray) -> np.ndarray:
    """A 40 Hz burst ramped in over three cycles [N*m] (the case's chug, shortened)."""
    ramp = np.clip((t - 0.02) * 40 / 3, 0.0, 1.0)
    return 1e4 * ramp * np.sin(2 * np.pi * 40 * t)


@pytest.fixture(scope="module")
def tunable(tmp_path_factory):
    """(case, temperature model, its tunable form at 25 degC, {name: FMU path})."""
    case = load_case("atlas-fire")
    model = parametric_model(case, "prony", {"temperature": (LOW, HIGH)}, training=4, held_out=4)
    tuned = model.tunable  # its start value the case's 25 degC
    folder = tmp_path_factory.mktemp("tunable")
    fmus = {
        "native2": build_fmu(tuned, folder / "n2.fmu", backend="native"),
        "native3": build_fmu(tuned, folder / "n3.fmu", backend="native", fmi_version=3),
        "pythonfmu": build_fmu(tuned, folder / "py.fmu", backend="pythonfmu"),
    }
    return case, model, tuned, fmus


def _run_fmi3(path, temperature: float, u: np.ndarray) -> np.ndarray:
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(
        guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.coSimulation.modelIdentifier
    )
    fmu.instantiate()
    fmu.setFloat64([vr["temperature"]], [temperature])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    y = []
    for k, value in enumerate(u):
        fmu.setFloat64([vr["booster_torque"]], [value])
        fmu.doStep(k * H, H)
        y.append(fmu.getFloat64([vr[n] for n in OUTPUTS]))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(y)


def _run(path, temperature: float | None, u: np.ndarray) -> tuple[np.ndarray, list[str]]:
    if path.name == "n3.fmu":
        return _run_fmi3(path, temperature, u), []
    slave = Slave(path, start=False, outputs=OUTPUTS)
    if temperature is not None:
        slave.fmu.setReal([slave.vr["temperature"]], [temperature])
    slave.start()
    y = slave.run(0.0, u, H)
    slave.close()
    return y, slave.messages


def _full_response(case, temperature: float, u: np.ndarray) -> np.ndarray:
    """The full modal model built at `temperature` from the case, stepped exactly (ZOH), outputs after
    each step as the FMU gives them."""
    full = full_torsion_model(case.with_temperature(temperature), "prony")
    names = list(full.output_units)
    y = full.stepper().simulate(np.append(u, 0.0), H)[1:]
    return y[:, [names.index(n) for n in OUTPUTS]]


def test_the_parameter_in_the_model_description(tunable):
    """temperature: causality parameter, fixed, initial exact, start the case's 298.15 K, min/max the range,
    unit K displayed in degC (offset -273.15), after every other variable (before FMI 3.0's time)."""
    _, _, _, fmus = tunable
    for name, path in fmus.items():
        assert validate_fmu(str(path)) == [], name
        md = read_model_description(str(path))
        variables = md.modelVariables
        parameter = next(v for v in variables if v.name == "temperature")
        assert (parameter.causality, parameter.variability, parameter.initial) == (
            "parameter",
            "fixed",
            "exact",
        )
        assert float(parameter.start) == 298.15
        assert (float(parameter.min), float(parameter.max)) == (LOW, HIGH)
        assert (parameter.unit, parameter.displayUnit) == ("K", "degC")
        unit = next(u for u in md.unitDefinitions if u.name == "K")
        assert [(d.name, d.factor, d.offset) for d in unit.displayUnits] == [("degC", 1.0, -273.15)]
        last = variables[-2] if name == "native3" else variables[-1]
        assert last is parameter and parameter.valueReference == len(variables) - (
            2 if name == "native3" else 1
        )
        assert "temperature a parameter from 0 degC to 40 degC" in md.description


def test_held_out_temperatures_against_the_full_model(tunable):
    """Between the training temperatures, each backend's response to a chug burst equals the full model
    built at that temperature from the case to within the model's measured error there (the largest over
    2-300 Hz and the outputs, its record); the backends agree with each other to 1e-9, and the
    temperature matters (the responses at the two temperatures differ by more than 1 %)."""
    case, model, _, fmus = tunable
    t = np.arange(0.0, 0.3, H)
    u = _chug(t)
    responses = {}
    for temperature, bound in zip(model.held_out[[0, -1], 0], model.errors[[0, -1]], strict=True):
        exact = _full_response(case, temperature, u)
        peak = np.abs(exact).max(axis=0)
        runs = {name: _run(path, temperature, u)[0] for name, path in fmus.items()}
        for name, y in runs.items():
            error = (np.abs(y - exact).max(axis=0) / peak).max()
            print(f"{name} at {temperature - 273.15:.2f} degC: {error:.2e} of peak (bound {bound:.2e})")
            assert error <= bound, (name, temperature, error)
        assert np.abs(runs["native2"] - runs["pythonfmu"]).max(axis=0) @ (1 / peak) <= 1e-9 * len(OUTPUTS)
        assert np.array_equal(runs["native2"], runs["native3"])
        responses[temperature] = exact
    cold, hot = responses.values()
    assert (np.abs(cold - hot).max(axis=0) / np.abs(cold).max(axis=0)).max() > 0.01


def test_at_its_start_value_it_is_the_fixed_fmu(tunable, tmp_path):
    """Not setting the parameter gives the case's temperature: the same response as today's fixed FMU
    (balanced truncation at the case's temperature) within both reductions' errors (2e-5 of each peak)."""
    case, _, _, fmus = tunable
    fixed = build_fmu(torsion_model(case, "prony"), tmp_path / "fixed.fmu", backend="native")
    u = _chug(np.arange(0.0, 0.2, H))
    reference, _ = _run(fixed, None, u)
    peak = np.abs(reference).max(axis=0)
    for name in ("native2", "pythonfmu"):
        y, _ = _run(fmus[name], None, u)
        assert (np.abs(y - reference).max(axis=0) / peak).max() <= 2e-5, name


@pytest.mark.parametrize("name", ["native2", "pythonfmu"])
def test_a_value_outside_the_range_or_after_initialization_is_refused(tunable, name):
    """fmi2Error and a log line naming the parameter and the range (the native FMU); pythonfmu's wrapper
    returns fmi2OK for every set call, so its FMU logs the same line and discards the next step."""
    _, _, _, fmus = tunable
    slave = Slave(fmus[name], start=False, outputs=OUTPUTS)
    vr = slave.vr["temperature"]
    if name == "native2":
        with pytest.raises(FMICallException):
            slave.fmu.setReal([vr], [HIGH + 1.0])
    else:
        slave.fmu.setReal([vr], [HIGH + 1.0])
        slave.fmu.setupExperiment(startTime=0.0)
        slave.fmu.enterInitializationMode()
        slave.fmu.exitInitializationMode()
        with pytest.raises(FMICallException):
            slave.fmu.doStep(0.0, H)
    assert any(
        "parameter temperature = 314.15 refused: outside the model's range 273.15 to 313.15 K (0 to 40 degC)"
        in m
        for m in slave.messages
    ), slave.messages
    slave.fmu.freeInstance()
    slave = Slave(fmus[name], outputs=OUTPUTS)  # started: initialization is over
    if name == "native2":
        with pytest.raises(FMICallException):
            slave.fmu.setReal([vr], [290.0])
    else:
        slave.fmu.setReal([vr], [290.0])
    assert any("has variability fixed" in m for m in slave.messages)
    slave.fmu.freeInstance()


def _pointer(array: np.ndarray):
    return array.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def test_model_exchange_derivatives_are_a_at_the_temperature(tunable):
    """The native FMU's state derivatives and directional derivatives at a random state are A(T) x + B u
    with A formed from the parameter (FMI 2.0 Model Exchange); the temperature is read back."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Model

    _, _, tuned, fmus = tunable
    path = fmus["native2"]
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Model(
        guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.modelExchange.modelIdentifier
    )
    fmu.instantiate()
    temperature = 290.0
    fmu.setReal([vr["temperature"]], [temperature])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    n = tuned.a_constant.shape[0]
    x = np.random.default_rng(3).standard_normal(n)
    fmu.setContinuousStates(_pointer(x), n)
    fmu.setReal([vr["booster_torque"]], [250.0])
    dx = np.zeros(n)
    fmu.getDerivatives(_pointer(dx), n)
    a, _ = tuned.matrices({"temperature": temperature})
    b = np.asarray(tuned.model.ss.B)[:, 0]
    expected = a @ x + b * 250.0
    assert np.abs(dx - expected).max() <= 1e-12 * np.abs(expected).max()
    derivatives = [v.valueReference for v in md.modelVariables if v.name.startswith("der(")]
    first_state = derivatives[0] - n  # the states come just before their derivatives
    column = fmu.getDirectionalDerivative(derivatives, [first_state], [1.0])
    assert np.abs(np.array(column) - a[:, 0]).max() <= 1e-12 * np.abs(a[:, 0]).max()
    assert fmu.getReal([vr["temperature"]]) == [temperature]
    fmu.terminate()
    fmu.freeInstance()


def test_the_fmu_state_carries_the_parameter(tunable):
    """A state serialized at one temperature and restored into an instance started at another continues as
    the first one would (the parameter and A travel with it)."""
    _, _, _, fmus = tunable
    u = _chug(np.arange(0.0, 0.1, H))
    for name in ("native2", "pythonfmu"):
        first = Slave(fmus[name], start=False, outputs=OUTPUTS)
        first.fmu.setReal([first.vr["temperature"]], [LOW])
        first.start()
        first.run(0.0, u[:100], H)
        state = first.fmu.serializeFMUstate(first.fmu.getFMUstate())
        expected = first.run(100 * H, u[100:], H)
        second = Slave(fmus[name], outputs=OUTPUTS)
        second.fmu.setFMUstate(second.fmu.deSerializeFMUstate(state))
        assert second.fmu.getReal([second.vr["temperature"]]) == [LOW], name
        assert np.array_equal(second.run(100 * H, u[100:], H), expected), name
        first.close()
        second.close()


def test_the_provenance_says_what_is_tunable(tunable):
    _, _, _, fmus = tunable
    record = read_provenance(fmus["native2"])
    assert record["tunable"] == [
        {"name": "temperature", "unit": "K", "start": 298.15, "min": LOW, "max": HIGH}
    ]
    assert record["reduction"]["parameters"] == {"temperature": {"unit": "K", "min": LOW, "max": HIGH}}


def test_a_damping_ratio_as_a_parameter(tmp_path):
    """The elastic law with the vehicle's damping ratio an FMU parameter (dimensionless, no display unit):
    at 0.009, neither trained nor a start value, each backend against the full model built with that
    ratio from the case (its accelerations' rows of C depend on the ratio too): the angle and the bond
    torque to the model's measured error (2-300 Hz), the acceleration to 1e-4 (the held input's steps drive
    it above 300 Hz, where the model is not checked: 1e-5 observed, docs/FMU.md); and the ratio matters
    (more than 1 % against the case's 0.02)."""
    import dataclasses

    case = load_case("atlas-fire")
    model = parametric_model(
        case, "elastic", {"vehicle_damping_ratio": (0.005, 0.05)}, training=2, held_out=3
    )
    u = _chug(np.arange(0.0, 0.3, H))
    damped = case.with_section("damping", dataclasses.replace(case.damping, vehicle_ratio=0.009))
    full = full_torsion_model(damped, "elastic")
    names = list(full.output_units)
    exact = full.stepper().simulate(np.append(u, 0.0), H)[1:][:, [names.index(n) for n in OUTPUTS]]
    peak = np.abs(exact).max(axis=0)
    nominal = None
    for backend in ("native", "pythonfmu"):
        path = build_fmu(model.tunable, tmp_path / f"{backend}.fmu", backend=backend)
        parameter = next(
            v for v in read_model_description(str(path)).modelVariables if v.causality == "parameter"
        )
        assert (parameter.name, parameter.unit, float(parameter.start)) == (
            "vehicle_damping_ratio",
            None,
            0.02,
        )
        slave = Slave(path, start=False, outputs=OUTPUTS)
        slave.fmu.setReal([slave.vr["vehicle_damping_ratio"]], [0.009])
        slave.start()
        y = slave.run(0.0, u, H)
        slave.close()
        error = np.abs(y - exact).max(axis=0) / peak
        accel = OUTPUTS.index("attach_accel")
        assert np.delete(error, accel).max() <= model.errors.max(), (backend, error, model.errors)
        assert error[accel] <= 1e-4, (backend, error)
        nominal = _run(path, None, u)[0]
    assert (np.abs(nominal - exact).max(axis=0) / peak).max() > 0.01


def test_libcosim_and_a_plain_c_host_run_it(tunable, tmp_path):
    """libcosimpy with the temperature set as an initial value gives fmpy's outputs (both backends, 1e-12 of
    peak); a plain C host (no Python), five instantiate-to-free cycles in one process, each the same last
    step as fmpy's run at the start value."""
    import subprocess

    from tests.fmu_build.libcosim import compile_c_host, run_libcosim, unpack_for_c_host

    _, _, _, fmus = tunable
    t = np.arange(0.0, 0.1 + H / 2, H)
    u = _chug(t)
    for name in ("native2", "pythonfmu"):
        cosim = run_libcosim(fmus[name], t, u, "booster_torque", list(OUTPUTS), {"temperature": 280.0})
        ours, _ = _run(fmus[name], 280.0, u[:-1])
        for i, output in enumerate(OUTPUTS):
            scale = np.abs(ours[:, i]).max()
            assert np.abs(cosim[output] - ours[:, i]).max() <= 1e-12 * scale, (name, output)
    fmu = unpack_for_c_host(fmus["native2"], tmp_path)
    host = compile_c_host(tmp_path)
    run = subprocess.run(
        fmu.command(host, "cycles", repr(H), str(fmu.n_outputs), "5"),
        input="\n".join(repr(float(v)) for v in u[:200]),
        capture_output=True,
        text=True,
        env=fmu.environment,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr[-400:]
    lines = run.stdout.splitlines()
    assert len(lines) == 5 and len(set(lines)) == 1
    md = read_model_description(str(fmus["native2"]))
    names = [v.name for v in md.modelVariables if v.causality == "output"][: fmu.n_outputs]
    last = dict(zip(names, (float(x) for x in lines[0].split()), strict=True))
    slave = Slave(fmus["native2"], outputs=OUTPUTS)
    expected = slave.run(0.0, u[:200], H)[-1]
    slave.close()
    for i, output in enumerate(OUTPUTS):
        assert abs(last[output] - expected[i]) <= 1e-12 * abs(expected[i]), output


def test_ports_and_fmi3_with_a_parameter(tmp_path):
    """A ported case (a roll-control torque, a gyro) with the vehicle's damping ratio a parameter, as a native
    FMI 3.0 FMU: valid; with the ratio set, both inputs driven differently, every output equals the
    parametric model at that ratio stepped exactly (1e-10 of peak)."""
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    from .conftest import PORT_OPTIONS

    case = load_case("atlas-fire").with_ports(*PORT_OPTIONS)
    model = parametric_model(
        case, "elastic", {"vehicle_damping_ratio": (0.005, 0.05)}, training=2, held_out=1
    )
    path = build_fmu(model.tunable, tmp_path / "ported3.fmu", backend="native", fmi_version=3)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    inputs, outputs = list(model.tunable.model.input_units), list(model.tunable.model.output_units)
    t = np.arange(0.0, 0.2, H)
    u = np.stack([_chug(t), 2e3 * np.sin(2 * np.pi * 7 * t)], axis=1)
    fmu = FMU3Slave(
        guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.coSimulation.modelIdentifier
    )
    fmu.instantiate()
    fmu.setFloat64([vr["vehicle_damping_ratio"]], [0.03])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    y = []
    for k in range(t.size):
        fmu.setFloat64([vr[n] for n in inputs], list(u[k]))
        fmu.doStep(k * H, H)
        y.append(fmu.getFloat64([vr[n] for n in outputs]))
    fmu.terminate()
    fmu.freeInstance()
    reference = model.at({"vehicle_damping_ratio": 0.03})
    stepper, d = reference.stepper(), np.asarray(reference.ss.D)
    expected = 0.0
    for j in range(len(inputs)):  # after the step y = C x + D u with the step's input (the next one not set)
        held = np.append(u[:, j], 0.0)
        expected = expected + stepper.simulate(held, H, input=j)[1:] + np.outer(held[:-1] - held[1:], d[:, j])
    scale = np.abs(expected).max(axis=0)
    assert (np.abs(np.array(y) - expected).max(axis=0) <= 1e-10 * scale).all()
    assert "gyro_rate" in outputs and "roll_control_torque" in inputs


def test_fmi3_refuses_a_value_outside_the_range_with_fmi3error(tunable):
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    _, _, _, fmus = tunable
    md = read_model_description(str(fmus["native3"]))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    messages = []
    fmu = FMU3Slave(
        guid=md.guid,
        unzipDirectory=extract(str(fmus["native3"])),
        modelIdentifier=md.coSimulation.modelIdentifier,
    )
    fmu.instantiate(
        loggingOn=True, logMessage=lambda env, status, category, message: messages.append(message.decode())
    )
    with pytest.raises(FMICallException, match="error"):
        fmu.setFloat64([vr["temperature"]], [LOW - 5.0])
    assert any("parameter temperature = 268.15 refused: outside the model's range" in m for m in messages), (
        messages
    )
    fmu.freeInstance()
