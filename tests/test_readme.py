"""The numbers README.md quotes from `make demo`'s run, against a fresh run of the same comparison (the
defaults of `lvtorsion compare atlas-fire`), so that the two cannot drift apart."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from modal_model import load_case
from response.compare import Settings, run_comparison
from response.report.comparison import summary
from response.report.demo_numbers import analog_block, block, demo_block, orders_block
from response.signals import Chug

README = (Path(__file__).parents[1] / "README.md").read_text(encoding="utf-8")


def _quoted(pattern: str) -> str:
    match = re.search(pattern, " ".join(README.split()))
    assert match, f"README no longer says: {pattern}"
    return match.group(1)


def test_the_generated_blocks_are_a_fresh_run_s():
    """The demo's conclusions and state counts, and the default models' orders, as a fresh run gives them
    (scripts/readme_numbers.py writes them)."""
    case = load_case("atlas-fire")
    comparison = run_comparison(case, Chug(), Settings())
    fresh = {
        "demo-numbers": demo_block(comparison, summary(comparison)),
        "model-orders": orders_block(case),
        "analog-table": analog_block(case),
    }
    for name, text in fresh.items():
        assert block(README, name) == text, f"README's {name} is out of date: run scripts/readme_numbers.py"


@pytest.mark.parametrize("command", ["lvtorsion compare atlas-fire --out out/atlas-fire --verify"])
def test_make_demo_is_the_command_readme_describes(command):
    makefile = (Path(__file__).parents[1] / "Makefile").read_text()
    assert command.split(" ", 1)[1] in makefile and command in README


def test_the_tunable_run_quotes_the_full_models_and_agrees_with_them():
    """The tunable FMU's table (examples/tunable_temperature.py; its 25 s build is
    scripts/readme_numbers.py's, not the tests'): its `full` columns are a fresh run of the unreduced
    model built at each temperature, and the FMU's peaks agree with them within the model's stated
    error."""
    import runpy

    example = runpy.run_path(str(Path(__file__).parents[1] / "examples" / "tunable_temperature.py"))
    content = block(README, "tunable-run")
    stated = float(re.search(r"within ([0-9.e+-]+) of each output's peak", content).group(1))
    rows = [line.strip("|").split("|") for line in content.splitlines() if re.match(r"\| -?\d", line)]
    assert [float(r[0]) for r in rows] == list(example["TEMPERATURES_C"])
    case = load_case("atlas-fire")
    _, torque, step = example["chug_history"](case)
    for celsius, accel, accel_full, bond, bond_full in ([float(x) for x in r] for r in rows):
        fresh = example["full_peaks"](case, celsius + 273.15, torque, step)
        assert f"{fresh['attach_accel']:.6g}" == f"{accel_full:.6g}"
        assert f"{fresh['propellant_interface_torque']:.6g}" == f"{bond_full:.6g}"
        for ours, full in ((accel, accel_full), (bond, bond_full)):
            assert abs(ours - full) <= stated * full + 5e-6 * full  # + the table's six digits


def test_the_bundled_survey_is_what_its_script_makes_and_the_update_run_quotes_it():
    """examples/atlas-fire-survey.csv is a fresh run of examples/atlas_fire_survey.py bit for bit (its data
    and its comments, the generating parameters); README's update-run block quotes those parameters and the
    case's, and each fitted value (the update's 40 s are scripts/readme_numbers.py's) is within 2σ of them."""
    import runpy

    from response.measured import read_measured
    from response.survey import synthetic_survey

    example = runpy.run_path(str(Path(__file__).parents[1] / "examples" / "atlas_fire_survey.py"))
    bundled = read_measured(example["SURVEY"])
    _, parameters, truth, article = example["test_article"]()
    settings = {k.lower(): example[k] for k in ("POINTS", "NOISE", "SEED")}
    fresh = synthetic_survey(article, "prony", example["CHANNELS"], band_hz=example["BAND_HZ"], **settings)
    assert np.array_equal(bundled.frequency_hz, fresh.frequency_hz)
    for ours, theirs in zip(bundled.channels, fresh.channels, strict=True):
        assert ours.name == theirs.name and np.array_equal(ours.values, theirs.values)
    stated = tuple(line.strip() for line in example["generating_lines"]())
    assert bundled.comments[: len(stated)] == stated
    rows = [line.strip("|").split("|") for line in block(README, "update-run").splitlines() if "| `" in line]
    assert [r[0].strip(" `") for r in rows] == [p.path for p in parameters]
    for row, p, t in zip(rows, parameters, truth, strict=True):
        assert f"{p.initial:.6g}" == row[1].strip() and f"{t:.6g}" == row[2].strip()
        value, std = (float(x) for x in row[3].split("±"))
        assert abs(value - t) < 2 * std
