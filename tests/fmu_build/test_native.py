"""The native FMU: validation, equality with the pythonfmu FMU and the reference, no Python at run time."""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmu_build.builder import build_fmu
from response.run import max_relative_difference, run_fmu, run_statespace
from tests.fmu_build.libcosim import compile_c_host, run_libcosim
from tests.helpers import CONTRACT_OUTPUTS, Slave, atlas_with_input_at, chug, full_model

# The viscoelastic reference is uncertain at ~3e-11 (three ZOH methods disagree by that much, VALIDATION).
# Against scipy's c2d: viscoelastic to 1e-10 (its matrix exponential accumulates round-off over 400 lightly
# damped steps: docs/VALIDATION.md section 7); prony to 3e-10 (measured 1.2e-10: relaxation poles up to
# 5.8e4 rad/s make ‖A h‖ about 60 at 1 ms, and c2d squares its way down); the others to 1e-12.
REFERENCE_TOLERANCE = {"elastic": 1e-12, "viscoelastic": 1e-10, "prony": 3e-10, "rigid": 1e-12}


def test_validates_with_the_same_interface_as_the_pythonfmu_fmu(native_fmus, atlas_fmus):
    for assumption, (path, model) in native_fmus.items():
        assert validate_fmu(str(path)) == []
        native, python = (
            read_model_description(str(path)),
            read_model_description(str(atlas_fmus[assumption][0])),
        )
        assert native.coSimulation.modelIdentifier == python.coSimulation.modelIdentifier

        def signals(md):
            return [
                (v.name, v.valueReference, v.causality, v.unit, v.description)
                for v in md.modelVariables
                if v.causality in ("input", "output")
            ]

        assert (
            signals(native)
            == signals(python)
            == [(v.name, v.valueReference, v.causality, v.unit, v.description) for v in python.modelVariables]
        )
        # Model Exchange too (the pythonfmu FMU is co-simulation only), with one state per state of the model.
        assert (
            python.modelExchange is None
            and native.modelExchange.modelIdentifier == python.coSimulation.modelIdentifier
        )
        assert len(native.derivatives) == np.asarray(model.ss.A).shape[0]
        assert native.coSimulation.canHandleVariableCommunicationStepSize
        assert not native.coSimulation.needsExecutionTool
        names = zipfile.ZipFile(path).namelist()
        assert {
            "sources/fmi2.c",
            "sources/model.c",
            "sources/model.h",
            "sources/lvtorsion_model.h",
            "sources/buildDescription.xml",
        } <= set(names)


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony", "rigid"])
@pytest.mark.parametrize("h", [1e-3, 7.3e-4])
def test_equals_the_pythonfmu_fmu_and_the_zoh_reference(native_fmus, atlas_fmus, assumption, h):
    path, model = native_fmus[assumption]
    t = np.arange(0.0, 0.3 + 1e-12, h)
    u = chug(t)
    native = run_fmu(path, t, u, "booster_torque", CONTRACT_OUTPUTS)
    python = run_fmu(atlas_fmus[assumption][0], t, u, "booster_torque", CONTRACT_OUTPUTS)
    assert max_relative_difference(native, python) < 1e-12
    assert max_relative_difference(native, run_statespace(model, t, u)) < REFERENCE_TOLERANCE[assumption]


def test_libcosim_runs_it(native_fmus):
    path, _ = native_fmus["elastic"]
    t = np.arange(0.0, 0.2 + 1e-12, 7.3e-4)
    u = chug(t)
    reference = run_fmu(path, t, u, "booster_torque", CONTRACT_OUTPUTS)
    cosim = run_libcosim(path, t, u, "booster_torque", CONTRACT_OUTPUTS)
    for name in CONTRACT_OUTPUTS:
        np.testing.assert_allclose(
            cosim[name],
            reference.outputs[name][1:],
            rtol=1e-12,
            atol=1e-12 * np.abs(reference.outputs[name]).max(),
        )


def test_state_reset_and_instances(native_fmus):
    path, _ = native_fmus["viscoelastic"]
    h = 1e-3
    u = chug(np.arange(0.0, 0.2, h))
    a, b = Slave(path), Slave(path)
    a.run(0.0, u[:80], h)
    b.run(0.0, -u[:80], h)  # a second instance in the same process, driven differently
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    first = a.run(0.08, u[80:], h)
    a.fmu.setFMUstate(state)
    np.testing.assert_array_equal(a.run(0.08, u[80:], h), first)
    restored = a.fmu.deSerializeFMUstate(blob)
    a.fmu.setFMUstate(restored)
    np.testing.assert_array_equal(a.run(0.08, u[80:], h), first)
    np.testing.assert_allclose(b.run(0.08, -u[80:], h), -first, rtol=1e-13, atol=1e-13 * np.abs(first).max())
    a.fmu.freeFMUstate(state)
    a.fmu.freeFMUstate(restored)
    a.fmu.reset()
    a.start()
    fresh = Slave(path)
    np.testing.assert_array_equal(a.run(0.0, u, h), fresh.run(0.0, u, h))
    for s in (a, b, fresh):
        s.close()


def test_binary_has_no_python(native_fmus, tmp_path):
    path, _ = native_fmus["rigid"]
    folder = Path(fmpy.extract(str(path), unzipdir=str(tmp_path / "x")))
    binary = next(folder.glob("binaries/linux64/*.so"))
    linked = subprocess.run(["ldd", str(binary)], capture_output=True, text=True, check=True).stdout
    assert "python" not in linked.lower()
    symbols = subprocess.run(["nm", "-D", str(binary)], capture_output=True, text=True, check=True).stdout
    assert not [line for line in symbols.splitlines() if "Py" in line.split()[-1]]


def test_runs_in_a_c_host_without_python(native_fmus, tmp_path):
    path, _ = native_fmus["elastic"]
    folder = Path(fmpy.extract(str(path), unzipdir=str(tmp_path / "fmu")))
    binary = next(folder.glob("binaries/linux64/*.so"))
    host = compile_c_host(tmp_path)
    assert "python" not in subprocess.run(["ldd", str(host)], capture_output=True, text=True).stdout.lower()
    h = 7.3e-4
    t = np.arange(0.0, 0.2 + 1e-12, h)
    u = chug(t)
    guid = read_model_description(str(path)).guid
    run = subprocess.run(
        [
            str(host),
            "run",
            str(binary),
            guid,
            (folder / "resources").as_uri(),
            repr(h),
            str(len(CONTRACT_OUTPUTS)),
        ],
        input="\n".join(repr(float(v)) for v in u[:-1]),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    values = np.array([[float(x) for x in line.split()] for line in run.stdout.splitlines()])
    reference = run_fmu(path, t, u, "booster_torque", CONTRACT_OUTPUTS)
    # Same binary, same inputs; fmpy interpolates its input at the sample times, which can move the last bits.
    for i, name in enumerate(CONTRACT_OUTPUTS):
        scale = np.abs(reference.outputs[name]).max()
        assert np.abs(values[:, i] - reference.outputs[name][1:]).max() <= 1e-13 * scale


def test_cli_backend_and_bad_backend(capsys, tmp_path):
    from tests.helpers import run

    target = tmp_path / "n.fmu"
    code, out, _ = run(
        capsys,
        "fmu",
        "disc-shaft-neoprene",
        "--assumption",
        "elastic",
        "--backend",
        "native",
        "-o",
        str(target),
    )
    assert code == 0 and "native backend" in out and validate_fmu(str(target)) == []
    from modal_model import InputError, load_case

    with pytest.raises(InputError, match="unknown backend"):
        build_fmu(
            full_model(load_case("atlas-fire"), "rigid"),
            tmp_path / "x.fmu",
            backend="fortran",
        )


def test_native_sources_compile_clean_with_all_warnings_as_errors(native_fmus, tmp_path):
    """-Wall -Wextra -Werror -pedantic under C99, with the FMU's own generated header."""
    folder = Path(fmpy.extract(str(native_fmus["prony"][0]), unzipdir=str(tmp_path / "src"))) / "sources"
    include = Path(fmpy.__file__).parent / "c-code"
    for source in sorted(p.name for p in folder.glob("*.c")):
        flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", f"-I{include}", f"-I{folder}"]
        command = ["cc", *flags, "-c", str(folder / source), "-o", str(tmp_path / f"{source}.o")]
        done = subprocess.run(command, capture_output=True, text=True)
        assert done.returncode == 0, (source, done.stderr)


def test_first_order_hold_inputs_give_the_exact_response_to_a_ramp(native_fmus):
    """canInterpolateInputs: with fmi2SetRealInputDerivatives each step integrates u + du t exactly, so a
    ramp input gives the exact continuous response at every communication point; the reference is the
    matrix exponential of the model augmented with the ramp's two integrators (scipy, not our stepper).
    With values only (zero-order hold) the same ramp lags half a step."""
    from scipy import linalg

    path, model = native_fmus["viscoelastic"]
    assert read_model_description(str(path)).coSimulation.canInterpolateInputs
    a, b, c, d = (np.asarray(x, dtype=float) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D))
    n, slope, h = a.shape[0], 2e6, 1e-3  # N*m/s
    block = np.zeros((n + 2, n + 2))
    block[:n, :n], block[:n, n] = a, b[:, 0]
    block[n, n + 1] = 1.0  # u' = slope (state n + 1), x' = A x + B u
    times = h * np.arange(1, 41)
    exact = []
    for t in times:
        x = linalg.expm(block * t) @ np.r_[np.zeros(n), 0.0, slope]
        exact.append(c @ x[:n] + d[:, 0] * x[n])
    exact = np.array(exact)
    ramp, hold = Slave(path), Slave(path)
    ramp_out, hold_out = [], []
    for t in times - h:
        for probe, out, derivative in ((ramp, ramp_out, True), (hold, hold_out, False)):
            probe.fmu.setReal([0], [slope * t])
            if derivative:
                probe.fmu.setRealInputDerivatives([0], [1], [slope])
            probe.fmu.doStep(t, h)
            out.append(probe.fmu.getReal(list(range(1, len(CONTRACT_OUTPUTS) + 1))))
    scale = np.abs(exact).max(axis=0)
    moving = scale > 0
    ramp_error = (np.abs(np.array(ramp_out) - exact).max(axis=0)[moving] / scale[moving]).max()
    hold_error = (np.abs(np.array(hold_out) - exact).max(axis=0)[moving] / scale[moving]).max()
    assert ramp_error < 1e-9 and hold_error > 1e-3, (ramp_error, hold_error)
    assert ramp.fmu.getReal([0])[0] == pytest.approx(slope * times[-1])  # the input moved along its line
    for probe in (ramp, hold):
        probe.close()


def test_directional_derivatives_are_the_feedthrough(tmp_path):
    """providesDirectionalDerivative: in co-simulation dy/du is D, exactly; with the input at the attachment
    station attach_accel feeds through (D != 0), the angles do not. The derivative must also be what the
    FMU does: the outputs' change per unit input change read through fmi2SetReal/fmi2GetReal. Knowns other
    than the input and unknowns other than outputs are refused."""
    from fmpy.fmi1 import FMICallException

    model = full_model(atlas_with_input_at("29"), "elastic")
    path = build_fmu(model, tmp_path / "fed.fmu", backend="native")
    assert read_model_description(str(path)).coSimulation.providesDirectionalDerivative
    probe = Slave(path)
    outputs = list(range(1, len(CONTRACT_OUTPUTS) + 1))
    probe.run(0.0, [3e4, -1e4], 1e-3)  # a state away from rest: the derivative must not depend on it
    derivative = np.array(probe.fmu.getDirectionalDerivative(outputs, [0], [2.0]))
    d = np.asarray(model.ss.D)[:, 0]
    assert list(derivative) == list(2.0 * d) and d[CONTRACT_OUTPUTS.index("attach_accel")] != 0.0
    before = np.array(probe.fmu.getReal(outputs))
    probe.fmu.setReal([0], [probe.fmu.getReal([0])[0] + 500.0])
    response = (np.array(probe.fmu.getReal(outputs)) - before) / 500.0
    np.testing.assert_allclose(2.0 * response, derivative, rtol=1e-9, atol=1e-12 * np.abs(before).max())
    with pytest.raises(FMICallException):
        probe.fmu.getDirectionalDerivative(outputs, [1], [1.0])
    probe.fmu.freeInstance()
