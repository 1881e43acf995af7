"""The pythonfmu FMU: exactness, validation, units, two importers, state, reset, faults, processes."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import zipfile
from concurrent.futures import ThreadPoolExecutor
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmu_build.builder import build_fmu, read_provenance
from fmu_build.model_description import model_identifier
from modal_model import InputError, load_case
from modal_model.models import ModelOptions, torsion_model
from response.run import FmuRunError, max_relative_difference, run_fmu, run_statespace
from tests.fmu_build.libcosim import run_libcosim
from tests.helpers import CONTRACT_OUTPUTS, Slave, atlas_with_input_at, chug, full_model

OUTPUTS = CONTRACT_OUTPUTS


def test_fmus_validate_and_declare_units(atlas_fmus):
    for assumption, (path, _model) in atlas_fmus.items():
        assert validate_fmu(str(path)) == []
        md = read_model_description(str(path))
        assert md.coSimulation.modelIdentifier == model_identifier("atlas-fire", assumption)
        assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
        units = {v.name: v.unit for v in md.modelVariables}
        assert units["booster_torque"] == "N.m" and units["attach_accel"] == "rad/s2"
        assert units["propellant_interface_shear_stress_36"] == "Pa"
        assert [v.name for v in md.modelVariables] == ["booster_torque", *OUTPUTS]
        assert [v.valueReference for v in md.modelVariables] == list(range(len(OUTPUTS) + 1))
        assert all(v.description for v in md.modelVariables)
        record = read_provenance(path)  # the full provenance in its resources; one sentence in description
        assert record["assumption"] == assumption and record["damping"]["vehicle_ratio"] == 0.02
        assert md.description.startswith(f"lvtorsion torsion model of atlas-fire, propellant {assumption}")
        assert len(md.description) < 300 and "{" not in md.description
        root = ElementTree.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
        assert [e.tag for e in root][:2] == ["CoSimulation", "UnitDefinitions"]
        initial = root.find("ModelStructure/InitialUnknowns")
        assert [u.get("index") for u in initial] == [str(i) for i in range(2, len(OUTPUTS) + 2)]
        # No output feeds through from the booster torque at station 24 (D is exactly zero there).
        assert all(u.get("dependencies") == "" for u in root.find("ModelStructure/Outputs"))


@pytest.mark.parametrize("h", [1e-3, 7.3e-4, 0.0021])
@pytest.mark.parametrize("shape", ["step", "chug"])
def test_fmu_equals_zoh_state_space(atlas_fmus, h, shape):
    path, model = atlas_fmus["elastic"]
    t = np.arange(0.0, 0.4 + 1e-12, h)
    u = np.where(t >= 0.01, 1e5, 0.0) if shape == "step" else chug(t)
    fmu = run_fmu(path, t, u, "booster_torque", OUTPUTS)
    reference = run_statespace(model, t, u)
    assert max_relative_difference(fmu, reference) < 1e-9


def test_three_fmus_in_one_process_give_their_own_results(atlas_fmus):
    t = np.arange(0.0, 0.3 + 1e-12, 1e-3)
    u = chug(t)
    results = {}
    for assumption, (path, model) in atlas_fmus.items():
        results[assumption] = run_fmu(path, t, u, "booster_torque", OUTPUTS)
        assert max_relative_difference(results[assumption], run_statespace(model, t, u)) < 1e-9
    twist = {a: np.abs(r.outputs["propellant_twist_36"]).max() for a, r in results.items()}
    assert twist["rigid"] == 0.0 and twist["elastic"] > 10 * twist["viscoelastic"] > 0.0


@pytest.mark.parametrize("assumption", ["elastic", "rigid"])
def test_libcosim_equals_fmpy(atlas_fmus, assumption):
    path, _ = atlas_fmus[assumption]
    t = np.arange(0.0, 0.2 + 1e-12, 7.3e-4)
    u = chug(t)
    fmpy_run = run_fmu(path, t, u, "booster_torque", OUTPUTS)
    cosim = run_libcosim(path, t, u, "booster_torque", OUTPUTS)
    for name in OUTPUTS:
        scale = np.abs(fmpy_run.outputs[name]).max()
        if scale == 0.0:
            assert np.abs(cosim[name]).max() == 0.0
        else:
            assert np.abs(cosim[name] - fmpy_run.outputs[name][1:]).max() / scale < 1e-12


def test_state_save_restore_serialize_and_reset(atlas_fmus):
    path, _ = atlas_fmus["viscoelastic"]
    h = 1e-3
    u = chug(np.arange(0.0, 0.2, h))
    slave = Slave(path)
    slave.run(0.0, u[:80], h)
    state = slave.fmu.getFMUstate()
    blob = slave.fmu.serializeFMUstate(state)
    first = slave.run(0.08, u[80:], h)
    slave.fmu.setFMUstate(state)
    again = slave.run(0.08, u[80:], h)
    np.testing.assert_array_equal(again, first)
    restored = slave.fmu.deSerializeFMUstate(blob)
    slave.fmu.setFMUstate(restored)
    np.testing.assert_array_equal(slave.run(0.08, u[80:], h), first)
    slave.fmu.freeFMUstate(state)
    slave.fmu.freeFMUstate(restored)
    assert np.abs(first).max() > 0
    # reset: a fresh start reproduces a fresh instance
    fresh = slave.run(0.2, u, h)  # continue (state non-zero) ...
    slave.fmu.reset()
    slave.start()
    after_reset = slave.run(0.0, u, h)
    other = Slave(path)
    np.testing.assert_array_equal(after_reset, other.run(0.0, u, h))
    assert not np.array_equal(fresh, after_reset)
    slave.close()
    other.close()


def test_runner_raises_on_a_truncated_run(atlas_fmus):
    path, _ = atlas_fmus["rigid"]
    t = np.arange(0.0, 0.05 + 1e-12, 1e-3)
    u = np.ones_like(t)
    u[20] = np.nan
    with pytest.raises(FmuRunError, match=r"run stopped at t = 0\.02 s .*not finite"):
        run_fmu(path, t, u, "booster_torque", OUTPUTS)


@pytest.mark.slow
def test_twenty_processes_load_and_run_three_fmus_and_exit_cleanly(atlas_fmus, tmp_path):
    paths = [str(p) for p, _ in atlas_fmus.values()]
    script = tmp_path / "run3.py"
    script.write_text(
        textwrap.dedent(f"""
        import numpy as np, fmpy
        t = np.arange(0.0, 0.05 + 1e-12, 1e-3)
        signal = np.zeros(t.size, dtype=[("time", "f8"), ("booster_torque", "f8")])
        signal["time"], signal["booster_torque"] = t, 1e5 * np.sin(2 * np.pi * 40 * t)
        for path in {paths!r}:
            r = fmpy.simulate_fmu(path, stop_time=0.05, output_interval=1e-3, input=signal, output=["twist"])
            assert r["time"].size == t.size
    """)
    )

    # One BLAS thread per process: two processes whose OpenBLAS threads spin for the cores (numpy's default
    # is a thread per core) take about 20 s each here instead of 0.7 s (docs/FMU.md).
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}

    def one(_):
        return subprocess.run(
            [sys.executable, str(script)], capture_output=True, text=True, timeout=120, env=env
        )

    with ThreadPoolExecutor(max_workers=2) as pool:  # two at a time on a 2-core machine
        runs = list(pool.map(one, range(20)))
    assert [r.returncode for r in runs] == [0] * 20, [r.stderr[-500:] for r in runs if r.returncode]


def test_bad_build_input(atlas_fmus, tmp_path):
    _, model = atlas_fmus["rigid"]
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(InputError, match="does not exist"):
        build_fmu(model, blocker / "x.fmu")
    with pytest.raises(InputError, match=r"end in \.fmu"):
        build_fmu(model, tmp_path / "x.zip")
    with pytest.raises(InputError, match="unknown assumption"):
        full_model(load_case("atlas-fire"), "plastic")


@pytest.mark.parametrize("backend", ["pythonfmu", "native"])
def test_the_same_model_builds_the_same_model_description(atlas_models, tmp_path, backend):
    """Deterministic GUID (a hash of the model and the tool version) and no build time: byte-identical XML;
    another model, another GUID."""
    model = atlas_models["rigid"]
    xml = []
    for k in range(2):
        path = build_fmu(model, tmp_path / f"{k}.fmu", backend=backend)
        xml.append(zipfile.ZipFile(path).read("modelDescription.xml"))
    assert xml[0] == xml[1] and b"generationDateAndTime" not in xml[0]
    other = build_fmu(
        atlas_models["elastic"],
        tmp_path / "e.fmu",
        backend=backend,
    )
    assert read_model_description(str(other)).guid != ElementTree.fromstring(xml[0]).get("guid")


@pytest.mark.parametrize("backend", ["pythonfmu", "native"])
def test_outputs_follow_a_direct_feedthrough_input_at_once(tmp_path, backend):
    """With the input at the attachment station attach_accel feeds through (D != 0): after fmi2SetReal and
    before any step fmi2GetReal returns D u, not the value from before the input changed (both backends)."""
    model = full_model(atlas_with_input_at("29"), "rigid")
    path = build_fmu(model, tmp_path / "fed.fmu", backend=backend)
    d = np.asarray(model.ss.D)[list(model.output_units).index("attach_accel"), 0]
    assert d > 0
    probe = Slave(path)
    vr = probe.vr["attach_accel"]
    assert probe.fmu.getReal([vr])[0] == 0.0
    probe.fmu.setReal([0], [250.0])
    assert probe.fmu.getReal([vr])[0] == pytest.approx(250.0 * d, rel=1e-12)
    probe.fmu.doStep(0.0, 1e-3)
    probe.fmu.setReal([0], [0.0])  # the step's motion remains, the feedthrough goes
    after = probe.fmu.getReal([vr])[0]
    probe.fmu.setReal([0], [250.0])
    assert probe.fmu.getReal([vr])[0] == pytest.approx(after + 250.0 * d, rel=1e-9)
    probe.fmu.freeInstance()


@pytest.mark.parametrize("backend", ["pythonfmu", "native"])
def test_an_fmu_without_the_rigid_roll_runs_the_elastic_part_exactly(tmp_path, backend, capsys):
    """--rigid-roll exclude on the command line: no double integrator left (the angles stay bounded under a
    net torque), the FMU equals its state-space model, validates, and says its motions are relative."""
    from response.cli import main

    path = tmp_path / "elastic-part.fmu"
    argv = ["fmu", "atlas-fire", "--assumption", "rigid", "--rigid-roll", "exclude", "-o", str(path)]
    assert main([*argv, "--backend", backend]) == 0, capsys.readouterr().err
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    angle = next(v for v in md.modelVariables if v.name == "attach_angle")
    assert "relative to the rigid-body roll" in angle.description
    experiment = md.defaultExperiment  # the case's [chug] run: 2 s of 0.5 ms steps
    assert (float(experiment.startTime), float(experiment.stopTime), float(experiment.stepSize)) == (
        0.0,
        2.0,
        5e-4,
    )
    # The command's model: reduced to its default tolerance, the rigid roll left out.
    model = torsion_model(load_case("atlas-fire"), "rigid", ModelOptions(rigid_roll="exclude"))
    assert f"{model.nstates} of " in md.description  # the description says the order
    assert read_provenance(path)["states"] == model.nstates
    t = np.arange(0.0, 0.4 + 1e-12, 1e-3)
    u = np.where(t > 0.01, 1e5, 0.0)  # a step: a net torque that would spin the whole vehicle up
    fmu_run = run_fmu(path, t, u, "booster_torque", OUTPUTS)
    reference = run_statespace(model, t, u)
    # The relative acceleration feeds through (−1/J: the rigid part responds at once, the station does not).
    # fmpy records the outputs at t_k before it sets the input of t_k, so their D u term is that of t_(k-1).
    d = np.asarray(model.ss.D)[:, 0]
    names = list(model.output_units)
    assert d[names.index("attach_accel")] < 0
    for name in OUTPUTS:
        lagged = reference.outputs[name] + d[names.index(name)] * (np.r_[0.0, u[:-1]] - u)
        scale = np.abs(lagged).max()
        assert np.abs(fmu_run.outputs[name] - lagged).max() <= 1e-9 * scale, name
    angle = fmu_run.outputs["attach_angle"]
    assert np.abs(angle).max() < 10 * np.abs(angle[t > 0.2]).max()  # bounded, not growing as t²


@pytest.mark.parametrize("backend", ["pythonfmu", "native"])
def test_section_torques_as_an_option(tmp_path, backend):
    """`--section-torques`: every section's torque among the FMU's outputs, with its unit and description,
    the same in both backends, and the FMU's run equal to the state space it was built from."""
    model = torsion_model(load_case("atlas-fire"), "rigid", ModelOptions(section_torques=True))
    path = build_fmu(model, tmp_path / "s.fmu", backend=backend)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    sections = [v for v in md.modelVariables if v.name.startswith("section_torque_")]
    assert len(sections) == 39 and all(v.unit == "N.m" for v in sections)
    assert "section 28-29" in next(v.description for v in sections if v.name == "section_torque_28_29")
    t = np.arange(0.0, 0.4, 5e-4)
    torque = chug(t)
    names = list(model.output_units)
    history = run_fmu(path, t, torque, "booster_torque", names)
    reference = run_statespace(model, t, torque)
    assert max_relative_difference(history, reference) < 1e-9
