"""`lvtorsion propellant --model prony`, `system --assumption prony`, `--temperature`, and bad Prony input."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest

from modal_model import load_case
from modal_model.propellant.prony import PronySeries
from tests.helpers import run

ATLAS_TEXT = (resources.files("modal_model.case") / "builtin" / "atlas-fire.toml").read_text()
FIT = """fit   = "storage-law"
band  = ["1 Hz", "3000 Hz"]"""


def test_propellant_prony_table_json_and_figure(capsys, tmp_path):
    png = tmp_path / "prony.png"
    code, out, _ = run(capsys, "propellant", "atlas-fire", "--model", "prony", "-o", str(png))
    assert code == 0 and "fitted to storage law" in out and "tan(delta)" in out
    assert png.read_bytes()[:4] == b"\x89PNG"
    code, out, _ = run(capsys, "propellant", "atlas-fire", "--model", "prony", "--json")
    data = json.loads(out)
    assert data["fit"]["band_hz"] == [1.0, 3000.0] and data["fit"]["storage_error"] < 1e-3
    assert len(data["terms"]) >= 5 and all(t["modulus_pa"] > 0 and t["time_s"] > 0 for t in data["terms"])
    assert min(data["loss_factor"]) > 0.3


def test_temperature_shifts_the_terms(capsys):
    _, out, _ = run(
        capsys, "propellant", "atlas-fire", "--model", "prony", "--json", "--temperature", "-20 degC"
    )
    cold = json.loads(out)
    _, out, _ = run(capsys, "propellant", "atlas-fire", "--model", "prony", "--json")
    warm = json.loads(out)
    assert cold["wlf_shift"] > 100 and warm["wlf_shift"] == 1.0
    ratio = cold["terms"][0]["time_s"] / warm["terms"][0]["time_s"]
    assert ratio == pytest.approx(cold["wlf_shift"], rel=1e-12)


def test_system_prints_complex_poles(capsys):
    code, out, _ = run(capsys, "system", "atlas-fire", "--assumption", "prony", "--json", "--count", "6")
    data = json.loads(out)
    assert code == 0 and data["method"] == "damped poles" and data["modes"][0]["rigid_body"]
    zeta = [m["damping_ratio"] for m in data["modes"][1:]]
    assert all(0.0 < z < 1.0 for z in zeta)  # damped by the material alone (vehicle undamped here)
    assert data["relaxation_poles"]["count"] > 0


def test_master_curve_with_wlf(tmp_path, capsys):
    """A master curve CSV (units in the header) from two terms off the fit's time grid: the case fits it and
    states its error truthfully (2 times per decade cannot place them exactly: about 2 %)."""
    truth = PronySeries(1.5e6, (4e6, 1e6), (3e-3, 4e-2))
    f = np.geomspace(0.5, 2000.0, 40)
    g = truth.complex_modulus(2 * np.pi * f)
    (tmp_path / "curve.csv").write_text(
        "frequency [Hz], storage [MPa], loss [MPa]\n"
        + "\n".join(
            f"{a:.17g},{b / 1e6:.17g},{c / 1e6:.17g}" for a, b, c in zip(f, g.real, g.imag, strict=True)
        )
    )
    text = ATLAS_TEXT.replace(FIT, 'master_curve = "curve.csv"')
    (tmp_path / "case.toml").write_text(text)
    case = load_case(tmp_path / "case.toml")
    fit = case.materials.prony.fit
    w = 2 * np.pi * f
    fitted = case.materials.prony.reference.complex_modulus(w)
    assert fit.storage_error == pytest.approx(np.abs(fitted.real / g.real - 1).max(), rel=1e-9)
    assert fit.storage_error < 0.05 and fit.loss_error < 0.08
    code, _, err = run(capsys, "statespace", str(tmp_path / "case.toml"), "--assumption", "prony")
    assert code == 0, err


@pytest.mark.parametrize(
    ("replace", "fragment"),
    [
        (
            'long_term_modulus = "1 MPa"\nterms = [{ modulus = "-2 MPa", time = "1 ms" }]',
            "propellant.prony.terms[0].modulus",
        ),
        ('long_term_modulus = "1 MPa"\nterms = [{ modulus = "2 MPa", time = "-1 ms" }]', "terms[0].time"),
        ('long_term_modulus = "1 MPa"\nterms = []', "non-empty array"),
        ('fit = "storage-law"\nband = ["3000 Hz", "1 Hz"]', "low < high"),
        ('fit = "storage-law"\nband = ["1 Hz", "3000 m"]', "propellant.prony.band"),
        ('master_curve = "curve.csv"', "must name its unit"),
        ('master_curve = "steps.csv"', "must increase strictly"),
        ('fit = "storage-law"\nband = ["1 Hz", "3000 Hz"]\nterms = []', "exactly one of"),
    ],
)
def test_bad_prony_input_exits_2(capsys, tmp_path, replace, fragment):
    (tmp_path / "curve.csv").write_text("frequency, storage, loss\n1,2,3\n2,3,4\n3,4,5\n")
    (tmp_path / "steps.csv").write_text("f [Hz], g1 [Pa], g2 [Pa]\n1,2,3\n3,3,4\n2,4,5\n")
    (tmp_path / "bad.toml").write_text(ATLAS_TEXT.replace(FIT, replace))
    out = tmp_path / "out"
    code, _, err = run(capsys, "compare", str(tmp_path / "bad.toml"), "--out", str(out), "--no-sweep")
    assert code == 2 and fragment in err and "Traceback" not in err and not out.exists()


def test_case_temperature_outside_the_wlf_range_is_refused(capsys, tmp_path):
    text = ATLAS_TEXT.replace('temperature   = "25 degC"', 'temperature   = "75 degC"')
    (tmp_path / "hot.toml").write_text(text)
    code, _, err = run(capsys, "statespace", str(tmp_path / "hot.toml"), "--assumption", "rigid")
    assert code == 2 and "outside the WLF data range" in err
