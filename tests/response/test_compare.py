"""The main job: `lvtorsion compare`: verification, physics, files, contract, atomicity, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from modal_model import load_case
from response.cli import main
from response.compare import Settings, run_comparison
from response.signals import Chug
from tests.helpers import full_model, run

CASE = load_case("atlas-fire")
QUICK = Settings(duration=0.6, step=5e-4, sweep=False)


@pytest.fixture(scope="module")
def default_run():
    return run_comparison(CASE, Chug(), Settings(duration=1.0, sweep_points=12, verify=True))


def test_fmu_runs_equal_the_state_space_forced_response(default_run):
    v = default_run.verification
    assert v is not None and v["fmu_vs_statespace"] < 1e-9 and v["reduced_vs_full"] < 1e-5
    assert set(default_run.results) == {"elastic", "viscoelastic", "prony", "rigid"}


def test_the_causal_comparison_is_the_frequency_response_ratio(default_run):
    """ratio_at_chug = |H_viscoelastic| / |H_prony| at 40 Hz, recomputed here from the models."""
    import control

    causal = default_run.causal
    assert causal["causal_assumption"] == "prony" and causal["at_chug_frequency_hz"] == 40.0
    w = np.array([2 * np.pi * 40.0])
    gains = {}
    for name in ("viscoelastic", "prony"):
        model = default_run.results[name].model
        k = list(model.output_units).index("attach_accel")
        gains[name] = abs(np.asarray(control.frequency_response(model.ss[k, 0], w).complex).ravel()[0])
    assert causal["ratio_at_chug"]["attach_accel"] == pytest.approx(
        gains["viscoelastic"] / gains["prony"], rel=1e-9
    )
    assert set(causal["ratio_over_sweep"]) == set(causal["ratio_at_chug"])


def test_rigid_propellant_does_not_twist(default_run):
    assert default_run.results["rigid"].peak("propellant_twist") == 0.0
    assert default_run.results["elastic"].peak("propellant_twist") > 0.0


def test_linear_in_amplitude():
    one = run_comparison(CASE, Chug(amplitude=1e4), QUICK)
    two = run_comparison(CASE, Chug(amplitude=2e4), QUICK)
    for name in one.results:
        for output in one.results[name].history.outputs:
            a, b = one.results[name].peak(output), two.results[name].peak(output)
            assert b == pytest.approx(2 * a, rel=1e-12, abs=1e-300)


def test_chug_at_a_system_mode_beats_one_between_modes():
    rigid_f = full_model(CASE, "rigid").omega[1:3] / (2 * np.pi)  # 40.7 and 59.6 Hz
    peaks = {}
    for label, f in (("mode", rigid_f[0]), ("between", rigid_f.mean())):
        result = run_comparison(CASE, Chug(frequency=float(f)), QUICK).results["rigid"]
        peaks[label] = result.peak("attach_accel")
    assert peaks["mode"] > 2 * peaks["between"]


def test_sweep_finds_the_resonance(default_run):
    sweep = default_run.sweep
    assert sweep.even_hz.size == 12
    f = sweep.frequency_hz["rigid"]
    assert f.size > 12 and np.all(np.diff(f) > 0) and np.isin(sweep.even_hz, f).all()
    rigid = sweep.peaks["rigid"]["attach_accel"]
    f1 = default_run.results["rigid"].system_frequencies[0].frequency_hz
    assert sweep.band[0] < f1 < sweep.band[1]
    highest_six = max(r.model.omega[6] for r in default_run.results.values()) / (2 * np.pi)
    assert sweep.band[1] >= highest_six  # covers the first six system modes
    assert rigid.max() > rigid[0]


def test_cli_writes_the_report(capsys, tmp_path):
    out = tmp_path / "report"
    code, stdout, _ = run(
        capsys, "compare", "--out", str(out), "--duration", "0.8 s", "--sweep-points", "6", "--verify"
    )
    assert code == 0 and "peak roll acceleration at the attachment [rad/s²]" in stdout
    files = {p.name for p in out.iterdir()}
    assert {
        "report.md",
        "summary.json",
        "time_histories.csv",
        "sweep.png",
        "bode.png",
        "time_attach.png",
        "time_interface.png",
        "time_twist.png",
    } <= files
    data = json.loads((out / "summary.json").read_text())
    assert data["case"] == "atlas-fire"
    assert {"kind", "frequency_hz", "amplitude_n_m"} <= set(data["input"])
    assert data["input"]["kind"] == "chug" and data["input"]["frequency_hz"] == 40.0
    keys = {
        "peak_attach_accel_rad_s2",
        "rms_attach_accel_rad_s2",
        "peak_propellant_interface_torque_n_m",
        "peak_propellant_interface_shear_stress_pa",
        "peak_propellant_twist_rad",
        "peak_twist_rad",
        "system_frequencies",
        "model",
    }
    assert set(data["assumptions"]) == {"elastic", "viscoelastic", "prony", "rigid"}
    assert data["causal"]["causal_assumption"] == "prony"
    assert all(keys <= set(v) for v in data["assumptions"].values())
    assert data["verification"]["fmu_vs_statespace"] < 1e-9
    prony = data["assumptions"]["prony"]["system_frequencies"]
    assert prony["kind"] == "damped poles" and all("damping_ratio" in m for m in prony["modes"])
    report = (out / "report.md").read_text()
    assert (
        "![sweep](sweep.png)" in report
        and "| peak roll acceleration at the attachment (station 29) [rad/s²] |" in report
    )
    assert "## Causal propellant" in report
    # no internal key in what a reviewer reads (the settings table below it names the settings)
    for key in (
        "frequency_hz",
        "amplitude_n_m",
        "vehicle_ratio",
        "propellant_ratio",
        "discrete_dampers",
        "True",
    ):
        assert key not in report.split("## What produced these numbers")[0], key
    assert "## What this shows" in report and "torque_diagram.png" in report
    assert {"torque_diagram.png", "section_torques.csv"} <= files
    assert sorted(p.name for p in (out / "fmus").iterdir()) == [
        f"atlas_fire_{a}.fmu" for a in sorted(data["assumptions"])
    ]
    assert all(v["fmu"].startswith("fmus/") for v in data["assumptions"].values())
    lines = (out / "time_histories.csv").read_text(encoding="utf-8").splitlines()
    header = next(line for line in lines if not line.startswith("#"))
    assert header.startswith("time [s],booster_torque [N·m],elastic.attach_angle [rad]")
    assert any(line.startswith("# prony:") and '"temperature_k": 298.15' in line for line in lines)
    # the folder is ours now: a second run may replace it without --force
    code, _, _ = run(
        capsys, "compare", "--out", str(out), "--duration", "0.5", "--no-sweep", "--amplitude", "2 kN*m"
    )
    assert code == 0 and json.loads((out / "summary.json").read_text())["input"]["amplitude_n_m"] == 2000.0
    assert [p.name for p in tmp_path.iterdir()] == ["report"]  # no partial or old folders left


def test_other_inputs(capsys, tmp_path):
    trace = tmp_path / "trace.csv"
    t = np.arange(0.0, 0.3, 1e-3)
    trace.write_text(
        "time [s], torque [kN*m]\n" + "\n".join(f"{a},{5 * np.sin(2 * np.pi * 45 * a)}" for a in t)
    )
    for extra, kind in (
        (["--input-csv", str(trace)], "csv"),
        (["--sine"], "sine"),
        (["--chirp", "20", "80"], "chirp"),
    ):
        out = tmp_path / kind
        code, _, err = run(capsys, "compare", "--out", str(out), "--duration", "0.4", "--no-sweep", *extra)
        assert code == 0, err
        assert json.loads((out / "summary.json").read_text())["input"]["kind"] == kind


def test_refuses_a_foreign_folder_and_writes_nothing_on_error(capsys, tmp_path, monkeypatch):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    code, _, err = run(capsys, "compare", "--out", str(foreign), "--duration", "0.4", "--no-sweep")
    assert code == 2 and "not created by lvtorsion" in err
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"]

    import response.report.comparison as report

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "plot_bode", boom)
    target = tmp_path / "interrupted"
    assert main(["compare", "--out", str(target), "--duration", "0.4", "--no-sweep"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert not target.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["foreign"]  # no partial folder


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--duration", "-1"], "--duration"),
        (["--duration", "1 kg"], "dimension"),
        (["--chug-frequency", "0"], "chug.frequency"),
        (["--input-csv", "missing.csv"], "no such file"),
        (["no-such-case"], "no built-in case"),
        (["disc-shaft-neoprene", "--step", "1 s"], "--step"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(capsys, tmp_path, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    if argv[0].startswith("--"):
        argv = ["atlas-fire", *argv]
    code, _out, err = run(capsys, "compare", *argv, "--out", str(tmp_path / "out"), "--no-sweep")
    assert code == 2 and fragment in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("time [s], torque [N*m]\n0,0\n2,1\n1,0\n", "increase strictly"),
        ("time [s], torque [N*m]\n0,0\n1,nan\n2,0\n", "non-finite"),
        ("garbage\n", ""),
    ],
)
def test_bad_csv_exits_2(capsys, tmp_path, text, fragment):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    code, _, err = run(
        capsys, "compare", "--input-csv", str(path), "--out", str(tmp_path / "o"), "--no-sweep"
    )
    assert code == 2 and fragment in err
    assert not (tmp_path / "o").exists()


def test_case_file_chug_section_is_checked(capsys, tmp_path):
    from importlib import resources

    text = (resources.files("modal_model.case") / "builtin" / "atlas-fire.toml").read_text()
    path = tmp_path / "case.toml"
    path.write_text(text.replace('frequency   = "40 Hz"', 'frequncy = "40 Hz"'))
    code, _, err = run(capsys, "compare", str(path), "--out", str(tmp_path / "o"), "--no-sweep")
    assert code == 2 and "did you mean 'frequency'" in err


def test_native_backend_gives_the_same_answer(capsys, tmp_path):
    outs = {}
    for backend in ("pythonfmu", "native"):
        out = tmp_path / backend
        code, _, err = run(
            capsys, "compare", "--out", str(out), "--duration", "0.4", "--no-sweep", "--backend", backend
        )
        assert code == 0, err
        outs[backend] = json.loads((out / "summary.json").read_text())
        assert outs[backend]["backend"] == backend
    for name, values in outs["native"]["assumptions"].items():
        for key, value in values.items():
            if key.endswith("_station"):
                assert value == outs["pythonfmu"]["assumptions"][name][key]
            elif key.startswith(("peak", "rms")):
                assert value == pytest.approx(
                    outs["pythonfmu"]["assumptions"][name][key], rel=1e-10, abs=1e-300
                )


def test_temperature_sweep(capsys, tmp_path):
    """The prony model against launch temperature: colder is stiffer (WLF), so the propellant twists less."""
    out = tmp_path / "cold-hot"
    code, _, err = run(
        capsys,
        "compare",
        "--out",
        str(out),
        "--duration",
        "0.4",
        "--no-sweep",
        "--temperature-sweep",
        "-20 degC",
        "50 degC",
        "3",
    )
    assert code == 0, err
    data = json.loads((out / "summary.json").read_text())["temperature_sweep"]
    assert data["temperature_c"] == pytest.approx([-20.0, 15.0, 50.0])
    twist = data["peak_propellant_twist"]
    assert twist[0] < twist[1] < twist[2]
    assert (out / "temperature.png").stat().st_size > 10_000
    assert "## Launch temperature" in (out / "report.md").read_text()


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--temperature-sweep", "-80 degC", "20 degC", "3"], "outside the WLF data range"),
        (["--temperature-sweep", "20 degC", "-20 degC", "3"], "LOW < HIGH"),
        (["--temperature-sweep", "-20 degC", "20 degC", "x"], "N must be an integer"),
        (["--temperature", "90 degC"], "outside the WLF data range"),
        (["--temperature", "hot"], "temperature with units"),
    ],
)
def test_bad_temperatures_exit_2_and_write_nothing(capsys, tmp_path, argv, fragment):
    out = tmp_path / "x"
    code, _, err = run(capsys, "compare", "--out", str(out), "--duration", "0.2", "--no-sweep", *argv)
    assert code == 2 and fragment in err and not out.exists()


def test_the_report_s_prony_frequencies_are_the_system_command_s_poles(default_run):
    """The causal law's system frequencies in the report are its damped poles, those `lvtorsion system
    --assumption prony` lists (its vehicle undamped: 2e-4 apart with the report's 2 % vehicle damping), not
    the relaxed modulus's elastic-like 225, 281, 288 rad/s."""
    from modal_model.coupled.poles import system_frequencies
    from modal_model.models import ModelOptions
    from response.report.system_report import system_answer

    report = [p.omega_n for p in default_run.results["prony"].system_frequencies[:5]]
    answer = system_answer(CASE, "prony", ModelOptions(), method=None, stress_constraint=False)
    command = [p.omega_n for p in system_frequencies(answer.model)][:5]
    np.testing.assert_allclose(report, command, rtol=5e-4)
    assert report[0] > 250.0
