"""The native FMU: validation, equality with the pythonfmu FMU and the reference, no Python at run time."""

from __future__ import annotations

import math
import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from fmu_build.builder import build_fmu
from response.run import max_relative_difference, run_fmu, run_statespace
from tests.fmu_build.libcosim import compile_c_host, run_libcosim
from tests.fmu_build.test_fmu import OUTPUTS, Slave, chug

# The viscoelastic reference is uncertain at ~3e-11 (three ZOH methods disagree by that much, VALIDATION).
# Against scipy's c2d: viscoelastic to 1e-10 (its matrix exponential accumulates round-off over 400 lightly
# damped steps: docs/VALIDATION.md section 7); prony to 3e-10 (measured 1.2e-10: relaxation poles up to
# 5.8e4 rad/s make ‖A h‖ about 60 at 1 ms, and c2d squares its way down); the others to 1e-12.
REFERENCE_TOLERANCE = {"elastic": 1e-12, "viscoelastic": 1e-10, "prony": 3e-10, "rigid": 1e-12}


def test_validates_with_the_same_interface_as_the_pythonfmu_fmu(native_fmus, atlas_fmus):
    for assumption, (path, _) in native_fmus.items():
        assert validate_fmu(str(path)) == []
        native, python = (
            read_model_description(str(path)),
            read_model_description(str(atlas_fmus[assumption][0])),
        )
        assert native.coSimulation.modelIdentifier == python.coSimulation.modelIdentifier
        key = [(v.name, v.valueReference, v.causality, v.unit, v.description) for v in native.modelVariables]
        assert key == [
            (v.name, v.valueReference, v.causality, v.unit, v.description) for v in python.modelVariables
        ]
        assert native.coSimulation.canHandleVariableCommunicationStepSize
        assert not native.coSimulation.needsExecutionTool
        names = zipfile.ZipFile(path).namelist()
        assert {
            "sources/lvtorsion_fmu.c",
            "sources/lvtorsion_model.h",
            "sources/buildDescription.xml",
        } <= set(names)


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony", "rigid"])
@pytest.mark.parametrize("h", [1e-3, 7.3e-4])
def test_equals_the_pythonfmu_fmu_and_the_zoh_reference(native_fmus, atlas_fmus, assumption, h):
    path, model = native_fmus[assumption]
    t = np.arange(0.0, 0.3 + 1e-12, h)
    u = chug(t)
    native = run_fmu(path, t, u, "booster_torque", OUTPUTS)
    python = run_fmu(atlas_fmus[assumption][0], t, u, "booster_torque", OUTPUTS)
    assert max_relative_difference(native, python) < 1e-12
    assert max_relative_difference(native, run_statespace(model, t, u)) < REFERENCE_TOLERANCE[assumption]


def test_libcosim_runs_it(native_fmus):
    path, _ = native_fmus["elastic"]
    t = np.arange(0.0, 0.2 + 1e-12, 7.3e-4)
    u = chug(t)
    reference = run_fmu(path, t, u, "booster_torque", OUTPUTS)
    cosim = run_libcosim(path, t, u, "booster_torque", OUTPUTS)
    for name in OUTPUTS:
        np.testing.assert_allclose(
            cosim[name],
            reference.outputs[name][1:],
            rtol=1e-12,
            atol=1e-12 * np.abs(reference.outputs[name]).max(),
        )


def test_state_reset_faults_and_instances(native_fmus):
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
    probe = Slave(path)
    with pytest.raises(Exception, match="fmi2SetReal"):  # refused when it arrives, not at the next step
        probe.fmu.setReal([0], [math.nan])
    assert any("is not finite" in m for m in probe.messages), probe.messages
    probe.fmu.freeInstance()
    probe = Slave(path)
    with pytest.raises(Exception, match="fmi2DoStep"):
        probe.fmu.doStep(0.0, 0.0)
    assert any("must be finite and > 0" in m for m in probe.messages), probe.messages
    probe.fmu.freeInstance()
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
        [str(host), "run", str(binary), guid, (folder / "resources").as_uri(), repr(h), str(len(OUTPUTS))],
        input="\n".join(repr(float(v)) for v in u[:-1]),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    values = np.array([[float(x) for x in line.split()] for line in run.stdout.splitlines()])
    reference = run_fmu(path, t, u, "booster_torque", OUTPUTS)
    # Same binary, same inputs; fmpy interpolates its input at the sample times, which can move the last bits.
    for i, name in enumerate(OUTPUTS):
        scale = np.abs(reference.outputs[name]).max()
        assert np.abs(values[:, i] - reference.outputs[name][1:]).max() <= 1e-13 * scale


def test_cli_backend_and_bad_backend(capsys, tmp_path):
    from tests.response.test_cli import run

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
            load_case("atlas-fire").statespace("rigid"),
            tmp_path / "x.fmu",
            case_name="a",
            attach_station="29",
            backend="fortran",
        )


def _status(call, *args) -> int:
    """The FMI status of a call (fmpy raises on fmi2Error and worse)."""
    try:
        call(*args)
    except FMICallException as exc:
        return exc.status
    return 0


ERROR = 3


def test_native_state_machine_refuses_misuse(native_fmus):
    """The misuse probes of issue 12 and more of the FMI 2.0 co-simulation state table: each forbidden call
    returns fmi2Error with a message naming the call and the state; the instance stays usable for diagnosis,
    reset and free."""
    path, _ = native_fmus["rigid"]
    probe = Slave(path, start=False)
    probe.fmu.setupExperiment(startTime=0.0)
    probe.fmu.enterInitializationMode()
    assert _status(probe.fmu.doStep, 0.0, 1e-3) == ERROR  # a step before fmi2ExitInitializationMode
    assert any("fmi2DoStep is not allowed in state initialization mode" in m for m in probe.messages)
    assert _status(probe.fmu.getReal, [1]) == 0  # diagnosis still allowed in the error state
    probe.fmu.reset()
    probe.start()
    probe.run(0.0, [1.0, 2.0], 1e-3)  # usable again after fmi2Reset
    probe.fmu.freeInstance()
    cases = [
        (lambda f: f.setReal([3], [1.0]), "only the input"),  # an output
        (lambda f: f.doStep(0.0, -1e-3), "must be finite and > 0"),  # a negative step
        (lambda f: f.setReal([0], [math.inf]), "is not finite"),  # an infinite input
        (
            lambda f: (f.terminate(), f.doStep(0.0, 1e-3)),
            "not allowed in state terminated",
        ),  # after terminate
        (lambda f: f.setupExperiment(startTime=0.0), "not allowed in state step complete"),
        (lambda f: f.enterInitializationMode(), "not allowed in state step complete"),
        (lambda f: f.setDebugLogging(True, ["logNonsense"]), "unknown log category"),
    ]
    for call, fragment in cases:
        probe = Slave(path)
        assert _status(call, probe.fmu) == ERROR, fragment
        assert any(fragment in m for m in probe.messages), (fragment, probe.messages)
        assert _status(probe.fmu.doStep, 0.0, 1e-3) == ERROR  # the error state holds until fmi2Reset
        probe.fmu.freeInstance()


def test_logging_honours_logging_on(native_fmus):
    path, _ = native_fmus["rigid"]
    quiet = Slave(path, logging=False)
    assert _status(quiet.fmu.doStep, 0.0, -1.0) == ERROR and quiet.messages == []
    quiet.fmu.freeInstance()


def test_serialized_state_of_another_model_is_refused(native_fmus):
    """The elastic and viscoelastic models have the same number of states (so the same state size): the
    header's GUID tells them apart."""
    a, b = Slave(native_fmus["elastic"][0]), Slave(native_fmus["viscoelastic"][0])
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    assert len(blob) == len(b.fmu.serializeFMUstate(b.fmu.getFMUstate()))
    assert _status(b.fmu.deSerializeFMUstate, blob) == ERROR
    assert any("belongs to another model" in m for m in b.messages)
    a.close()
    b.fmu.freeInstance()


def test_native_sources_compile_clean_with_all_warnings_as_errors(native_fmus, tmp_path):
    """-Wall -Wextra -Werror -pedantic under C99, with the FMU's own generated header."""
    folder = Path(fmpy.extract(str(native_fmus["prony"][0]), unzipdir=str(tmp_path / "src")))
    include = Path(fmpy.__file__).parent / "c-code"
    done = subprocess.run(
        [
            "cc",
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            f"-I{include}",
            f"-I{folder / 'sources'}",
            "-c",
            str(folder / "sources" / "lvtorsion_fmu.c"),
            "-o",
            str(tmp_path / "fmu.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
