"""The continuum grain through the command line: the propellant listing, a model, the main job."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from modal_model import load_case
from modal_model.grain.continuum import closed_form_modes
from tests.helpers import run


def test_propellant_lists_the_grain_modes_with_their_labels(capsys):
    code, out, err = run(
        capsys, "propellant", "atlas-fire", "--coupling-model", "continuum", "--modes", "10", "--json"
    )
    assert code == 0, err
    data = json.loads(out)
    modes = data["modes"]
    assert data["coupling_model"] == "continuum" and len(modes) == 10
    assert {"omega_rad_s", "frequency_hz", "omega_elastic_rad_s"} <= set(modes[0])
    assert [(m["n"], m["m"]) for m in modes[:3]] == [(1, 0), (1, 1), (1, 2)]
    exact, _ = closed_form_modes(
        load_case("atlas-fire").with_coupling_model("continuum").system.grain(), 2, 12
    )
    np.testing.assert_allclose([m["omega_rad_s"] for m in modes], exact[:10], rtol=1e-3)


def test_statespace_with_the_continuum_is_smaller(capsys):
    code, out, err = run(
        capsys, "statespace", "atlas-fire", "--assumption", "elastic", "--coupling-model", "continuum"
    )
    assert code == 0, err
    assert "reduced from 136 states" in out.splitlines()[1]  # 184 for the slices


def test_compare_runs_the_continuum_and_verifies_its_fmus(capsys, tmp_path):
    code, out, err = run(
        capsys, "compare", "atlas-fire", "--coupling-model", "continuum", "--out", str(tmp_path / "c"),
        "--duration", "0.2", "--no-sweep", "--verify", "--backend", "native",
    )  # fmt: skip
    assert code == 0, err
    line = next(x for x in out.splitlines() if x.startswith("verification"))
    fmu, reduced = (float(x) for x in re.findall(r"\d\.\d+e[-+]\d+", line))
    assert fmu < 1e-9 and reduced < 1e-5, line


def test_a_bad_coupling_model_is_refused(capsys):
    with pytest.raises(SystemExit) as info:
        run(capsys, "statespace", "atlas-fire", "--assumption", "elastic", "--coupling-model", "slabs")
    assert info.value.code == 2 and "--coupling-model" in capsys.readouterr().err
