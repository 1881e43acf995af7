"""`lvtorsion dispersion`: engines that agree bit for bit, statistics, known sensitivities, bad input."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import load_case
from modal_model.models import FULL, case_models
from response.cli import main
from response.compare import Settings, run_comparison
from response.signals import Chug
from response.study.dispersion import _engine, batches
from response.study.variations import parse_variation

CHAIN = str(Path(__file__).parents[1] / "cases" / "chain.toml")
VARY = [
    "--vary",
    "propellant.shear_modulus=uniform(0.8 MPa, 1.2 MPa)",
    "--vary",
    "chug.frequency=normal(40 Hz, 3 Hz)",
    "--vary",
    "vehicle.stiffness_scale=lognormal(1, 1.1)",
]


def dispersion(tmp_path, name, *argv, case=CHAIN):
    out = tmp_path / name
    code = main(["dispersion", case, "--out", str(out), "--duration", "0.5 s", *argv])
    return code, out


def read_samples(out: Path) -> tuple[list[str], np.ndarray]:
    with (out / "samples.csv").open() as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array([[float(x) for x in row[:-1]] for row in rows[1:]])


@pytest.mark.slow
def test_every_engine_gives_the_same_samples_bit_for_bit(tmp_path, cluster, capsys):
    """synchronous (this process), local (an embedded LocalCluster) and a real cluster of separate processes,
    with different numbers of workers and so different batches: identical samples.csv."""
    runs = {
        "sync": ("--scheduler", "synchronous"),
        "local": ("--scheduler", "local", "--workers", "2"),
        "cluster": ("--scheduler", cluster),
    }
    outs = {}
    for name, engine in runs.items():
        code, outs[name] = dispersion(tmp_path, name, "--samples", "9", "--seed", "7", *VARY, *engine)
        assert code == 0, capsys.readouterr().err
    reference = (outs["sync"] / "samples.csv").read_bytes()
    for name in ("local", "cluster"):
        assert (outs[name] / "samples.csv").read_bytes() == reference, name
    engines = {n: json.loads((o / "summary.json").read_text())["engine"] for n, o in outs.items()}
    assert engines["sync"] == "synchronous" and "LocalCluster (2" in engines["local"]
    assert cluster in engines["cluster"] and "(2 workers)" in engines["cluster"]
    header, values = read_samples(outs["sync"])
    assert header[1:4] == [
        "propellant.shear_modulus [MPa]",
        "chug.frequency [Hz]",
        "vehicle.stiffness_scale [-]",
    ]
    assert np.unique(values[:, 1]).size == 9  # nine different samples
    assert {"samples.csv", "summary.json", "exceedance.png", "sensitivity.png", "report.md"} <= {
        p.name for p in outs["sync"].iterdir()
    }


def _worker_settings() -> tuple[str | None, bool]:
    import dask

    return os.environ.get("MALLOC_TRIM_THRESHOLD_"), dask.config.get("distributed.worker.profile.enabled")


def test_local_workers_start_without_dask_s_trim_threshold_and_profiler(monkeypatch):
    """The two Dask defaults that cost a study a third of its speed (docs/VALIDATION.md section 8) are off
    in the embedded cluster's worker processes, whatever this process was started with."""
    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    client, cluster, count, _ = _engine("local", 1)
    try:
        assert count == 1
        assert list(client.run(_worker_settings).values()) == [(None, False)]
    finally:
        client.close()
        cluster.close()


@given(samples=st.integers(1, 20000))
@settings(max_examples=60, deadline=None)
def test_batches_cover_every_sample_once(samples):
    parts = batches(samples)
    assert [k for batch in parts for k in batch] == list(range(samples))
    assert max(map(len, parts)) <= 50


def test_summary_statistics_are_numpy_s_on_the_samples(tmp_path):
    code, out = dispersion(tmp_path, "s", "--samples", "12", "--scheduler", "synchronous", *VARY)
    assert code == 0
    header, values = read_samples(out)
    data = json.loads((out / "summary.json").read_text())
    for assumption in ("elastic", "rigid"):
        for output in ("attach_accel", "propellant_interface_shear_stress_c", "twist"):
            column = next(i for i, h in enumerate(header) if h.startswith(f"{assumption}.{output} ["))
            x = values[:, column]
            entry = data["assumptions"][assumption][output]
            assert entry["mean"] == pytest.approx(x.mean(), rel=1e-14)
            assert entry["sd"] == pytest.approx(x.std(ddof=1), rel=1e-12)
            for key, q in (("p50", 50), ("p95", 95), ("p99", 99), ("p99_87", 99.87)):
                assert entry[key] == pytest.approx(np.percentile(x, q), rel=1e-14)
            worst = int(values[x.argmax(), 0])
            assert entry["max"] == x.max() and entry["worst_sample"]["index"] == worst
            assert entry["worst_sample"]["inputs"]["chug.frequency [Hz]"] == values[worst, 2]
    assert data["samples"] == 12 and data["seed"] == 0 and data["failed"] == []


def test_nothing_varied_gives_zero_spread_and_the_compare_peaks(tmp_path):
    """The exact route's peaks are compare's on the full models (its FMUs, tied to control.forced_response);
    the reduced route's are within the study's measured error of them."""
    case = load_case("atlas-fire")
    runs = {}
    for route in ("exact", "reduced"):
        argv = ["--samples", "2", "--scheduler", "synchronous", *(["--exact"] if route == "exact" else [])]
        code, out = dispersion(tmp_path, route, *argv, case="atlas-fire")
        assert code == 0
        runs[route] = json.loads((out / "summary.json").read_text())
    values = case.chug
    step = values.pop("step")
    values.pop("duration")
    comparison = run_comparison(
        case, Chug(**values), Settings(duration=0.5, step=step, sweep=False, verify=True), options=FULL
    )
    assert comparison.verification["fmu_vs_statespace"] < 1e-9
    check = runs["reduced"]["route"]["check"]
    assert check["samples"] == [0, 1] and check["within_tolerance"]
    for assumption, result in comparison.results.items():
        for output in ("attach_accel", "twist", "propellant_interface_shear_stress", "propellant_twist"):
            exact = runs["exact"]["assumptions"][assumption][output]
            assert exact["sd"] == 0.0 and exact["p50"] == exact["max"]
            assert exact["max"] == pytest.approx(result.peak(output), rel=1e-9, abs=1e-300)
            reduced = runs["reduced"]["assumptions"][assumption][output]["max"]
            measured = check["per_output"][assumption][output]
            assert abs(reduced - exact["max"]) <= measured * exact["max"] * (1 + 1e-9) + 1e-300
    models = runs["reduced"]["route"]["models"]
    assert all(m["method"].startswith("rational Krylov") for m in models.values())
    full_states = {a: m.nstates for a, m in case_models(case, FULL).items()}
    for assumption, model in models.items():
        assert model["states_max"] < full_states[assumption]
    assert models["prony"]["states_max"] < 704 / 5
    assert "Nothing is varied" in (out / "report.md").read_text()


def test_varying_only_the_amplitude_scales_every_peak_linearly(tmp_path):
    code, out = dispersion(
        tmp_path,
        "a",
        "--samples",
        "8",
        "--scheduler",
        "synchronous",
        "--vary",
        "chug.amplitude=uniform(5 kN*m, 15 kN*m)",
    )
    assert code == 0
    _, values = read_samples(out)
    amplitude = values[:, 1]
    peaks = values[:, 2:]
    moving = peaks.max(axis=0) > 0
    per_unit = peaks[:, moving] / amplitude[:, None]
    np.testing.assert_allclose(per_unit, np.broadcast_to(per_unit[0], per_unit.shape), rtol=1e-10)
    data = json.loads((out / "summary.json").read_text())
    for assumption, by_output in data["sensitivity_spearman"].items():
        for output, rho in by_output.items():
            if data["assumptions"][assumption][output]["max"] > 0:
                assert rho["chug.amplitude [kN*m]"] == pytest.approx(1.0), (assumption, output)


def test_a_failing_sample_is_recorded_and_the_study_goes_on(tmp_path, capsys):
    """A normal modulus with a large spread samples negative moduli: those samples fail with the case
    file's own message, the others run."""
    code, out = dispersion(
        tmp_path, "f", "--samples", "10", "--seed", "3", "--scheduler", "synchronous",
        "--vary", "propellant.shear_modulus=normal(1 MPa, 1 MPa)",
    )  # fmt: skip
    assert code == 0
    data = json.loads((out / "summary.json").read_text())
    assert 0 < len(data["failed"]) < 10
    assert all(
        "shear_modulus" in f["error"] and f["inputs"]["propellant.shear_modulus [MPa]"] <= 0
        for f in data["failed"]
    )
    with (out / "samples.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert sum(1 for r in rows[1:] if r[-1]) == len(data["failed"])
    assert "failed" in capsys.readouterr().out and "Failed samples" in (out / "report.md").read_text()


def test_the_case_file_s_dispersion_table_and_the_command_line_winning(tmp_path):
    text = Path(CHAIN).read_text() + (
        '\n[dispersion]\nsamples = 5\nseed = 11\nvary = ["chug.frequency=uniform(30 Hz, 35 Hz)", '
        '"propellant.shear_modulus=uniform(0.9 MPa, 1.1 MPa)"]\n'
    )
    case = tmp_path / "chain-dispersion.toml"
    case.write_text(text)
    code, out = dispersion(
        tmp_path,
        "t",
        "--scheduler",
        "synchronous",
        "--vary",
        "chug.frequency=uniform(50 Hz, 51 Hz)",
        case=str(case),
    )
    assert code == 0
    header, values = read_samples(out)
    data = json.loads((out / "summary.json").read_text())
    assert data["samples"] == 5 and data["seed"] == 11
    frequency = values[:, header.index("chug.frequency [Hz]")]
    assert ((frequency >= 50) & (frequency <= 51)).all()
    modulus = values[:, header.index("propellant.shear_modulus [MPa]")]
    assert ((modulus >= 0.9) & (modulus <= 1.1)).all()


def test_temperature_takes_offset_units_and_a_spread_in_kelvin():
    document = load_case("atlas-fire").to_document()
    v = parse_variation("propellant.temperature=normal(25 degC, 10 K)", document)
    assert (v.a, v.b) == (25.0, 10.0) and v.describe() == "propellant.temperature = normal(25 °C, 10 K)"
    assert parse_variation("propellant.temperature=uniform(-40 degC, 140 degF)", document).b == pytest.approx(
        60.0
    )


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--vary", "propellant.nonsense=uniform(1 MPa, 2 MPa)"], "unknown field 'propellant.nonsense'"),
        (["--vary", "propellant.shear_modulus=uniform(1 m, 2 m)"], "has dimension [length]"),
        (["--vary", "propellant.shear_modulus=gamma(1 MPa, 2 MPa)"], "unknown distribution 'gamma'"),
        (["--vary", "propellant.shear_modulus=normal(1 MPa, -1 MPa)"], "SD must be >= 0"),
        (["--vary", "propellant.shear_modulus=uniform(2 MPa, 1 MPa)"], "LOW <= HIGH"),
        (["--vary", "propellant.shear_modulus=lognormal(1 MPa, 0.5)"], "FACTOR >= 1"),
        (["--vary", "propellant.shear_modulus 1 MPa"], "expected NAME=DIST(A, B)"),
        (["--samples", "0"], "must be an integer >= 1"),
        (["--scheduler", "tcp://127.0.0.1:9"], "cannot reach the Dask scheduler"),
        (["--scheduler", "everywhere"], "expected synchronous, local or tcp://HOST:PORT"),
        (["--assumption", "viscoelastic"], "not available"),
    ],
)
def test_bad_input_exits_2_in_one_line_and_writes_nothing(tmp_path, capsys, argv, fragment):
    if argv[0] == "--samples":  # refused by argparse: exit status 2 as well
        with pytest.raises(SystemExit) as exc:
            dispersion(tmp_path, "bad", *argv)
        assert exc.value.code == 2
    else:
        assert dispersion(tmp_path, "bad", *argv)[0] == 2
    err = capsys.readouterr().err
    assert fragment in err, err
    if argv[0] != "--samples":  # argparse's own refusals print the usage line too
        assert len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "bad").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".bad")]


def test_samples_leave_the_study_s_document_as_it_was():
    """Each sample writes its values into copies of the tables it changes ([chug] new where the case has
    none), not into the document every sample starts from."""
    import copy

    from response.study.dispersion import make_study
    from response.study.samples import run_sample

    study = make_study(load_case(CHAIN), [v for v in VARY if "=" in v], samples=3, seed=2, check=0)
    before = copy.deepcopy(study.document)
    samples = [run_sample(study, k, study.seed_of(k)) for k in range(3)]
    assert study.document == before
    assert all(s.error is None for s in samples) and len({s.inputs for s in samples}) == 3


def test_a_law_without_a_temperature_builds_its_model_once_in_a_temperature_study(monkeypatch):
    """Only the temperature varies: the prony law's model is built for each sample, the elastic and rigid
    laws' once (their models do not depend on it); the elastic peaks are then the same in every sample and
    equal to a study that rebuilt them (the reuse is exact)."""
    from response.study import dispersion, samples

    built = []
    original = samples.torsion_model

    def counting(case, assumption, options):
        built.append(assumption)
        return original(case, assumption, options)

    monkeypatch.setattr(samples, "torsion_model", counting)
    samples._MODELS.clear()
    case = load_case("atlas-fire")
    vary = ["propellant.temperature=uniform(-30 degC, 50 degC)"]
    study = dispersion.make_study(
        case, vary, samples=4, seed=3, assumptions=["elastic", "prony", "rigid"], check=0
    )
    assert study.ignored == {
        "elastic": ("propellant.temperature",),
        "prony": (),
        "rigid": ("propellant.temperature",),
    }
    result = dispersion.run_study(study, "synchronous")
    assert built.count("prony") == 4 and built.count("elastic") == 1 and built.count("rigid") == 1
    elastic = result.values("elastic", "propellant_interface_shear_stress")
    assert np.unique(elastic).size == 1
    assert np.unique(result.values("prony", "propellant_interface_shear_stress")).size == 4
    samples._MODELS.clear()
    rebuilt = dispersion.run_study(dataclasses.replace(study, ignored={}), "synchronous")
    assert np.array_equal(rebuilt.values("elastic", "propellant_interface_shear_stress"), elastic)


def test_a_study_says_what_it_does_with_the_grain_s_mesh():
    """A continuum grain: one mesh for samples that vary its material, a new one per sample where a varied
    field shapes it (said in the study and its route record); the slices have no mesh to speak of."""
    from response.study import dispersion

    grain = load_case("atlas-fire").with_coupling_model("continuum")
    material = dispersion.make_study(
        grain, ["propellant.shear_modulus=uniform(150 psi, 250 psi)"], samples=2, seed=1,
        assumptions=["elastic"], check=0,
    )  # fmt: skip
    assert material.grain.startswith("one mesh")
    shape = dispersion.make_study(
        grain, ["propellant.outer_radius=normal(14.85 in, 0.01 in)"], samples=2, seed=1,
        assumptions=["elastic"], check=0,
    )  # fmt: skip
    assert shape.grain.startswith("meshed again") and "propellant.outer_radius" in shape.grain
    slices = dispersion.make_study(
        load_case("atlas-fire"), ["propellant.shear_modulus=uniform(150 psi, 250 psi)"], samples=2, seed=1,
        assumptions=["elastic"], check=0,
    )  # fmt: skip
    assert slices.grain is None
