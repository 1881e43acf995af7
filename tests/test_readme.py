"""The numbers README.md quotes from `make demo`'s run, against a fresh run of the same comparison (the
defaults of `lvtorsion compare atlas-fire`), so that the two cannot drift apart."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from modal_model import load_case
from response.compare import Settings, run_comparison
from response.signals import Chug

README = (Path(__file__).parents[1] / "README.md").read_text(encoding="utf-8")


def _quoted(pattern: str) -> str:
    match = re.search(pattern, " ".join(README.split()))
    assert match, f"README no longer says: {pattern}"
    return match.group(1)


def test_the_demo_s_quoted_ratios_are_today_s():
    comparison = run_comparison(load_case("atlas-fire"), Chug(), Settings())
    twist = {a: r.peak("propellant_twist") for a, r in comparison.results.items()}
    elastic_over_causal = _quoted(r"shear twist \(worst slice\) peaks at ([\d.]+) times the causal one's")
    assert f"{twist['elastic'] / twist['prony']:.1f}" == elastic_over_causal
    at_chug = _quoted(r"quasi-elastic model's twist is ([\d.]+) times the causal one at 40 Hz")
    assert f"{comparison.causal['ratio_at_chug']['propellant_twist']:.2f}" == at_chug
    over_sweep = _quoted(r"and up to ([\d.]+) times across the sweep")
    assert f"{comparison.causal['ratio_over_sweep']['propellant_twist']['max']:.0f}" == over_sweep


@pytest.mark.parametrize("command", ["lvtorsion compare atlas-fire --out out/atlas-fire --verify"])
def test_make_demo_is_the_command_readme_describes(command):
    makefile = (Path(__file__).parents[1] / "Makefile").read_text()
    assert command.split(" ", 1)[1] in makefile and command in README
