"""The bundled synthetic modal survey of atlas-fire (examples/atlas-fire-survey.csv) and the update README's
"Against test data" runs on it.

The test article is atlas-fire with four values changed (GENERATING): its Prony propellant 15 % stiffer
(every modulus of the series), the vehicle's modal damping 0.03 instead of 0.02, the X-259 motor's joint to
the adapter (spring 29-38) 30 % softer and the adapter's spring 29-30 15 % softer. Its FRFs per N·m of
booster torque at station 24 are those of the exact bonded-annulus reference (not the model's matrices) at
ten accelerometers, 500 frequencies over 5-150 Hz, with complex Gaussian noise of 1 % of each channel's
peak (seed 2026). The file's comment lines say so.

    .venv/bin/python examples/atlas_fire_survey.py          # writes the CSV
    .venv/bin/python examples/atlas_fire_survey.py --update # and prints README's update-run table
"""

from __future__ import annotations

import sys
from pathlib import Path

from modal_model import load_case
from modal_model.case import case_from_document
from response.survey import synthetic_survey, write_csv
from response.updating import parse_fit, trial_document, update

SURVEY = Path(__file__).with_name("atlas-fire-survey.csv")
#: field -> factor on the case's value: the test article.
GENERATING = {
    "propellant.prony.modulus_scale": 1.15,
    "damping.vehicle_ratio": 1.5,
    "vehicle.springs[37].stiffness": 0.7,
    "vehicle.springs[28].stiffness": 0.85,
}
CHANNELS = [f"accel:{s}" for s in ("24", "4", "10", "19", "27", "29", "31", "36", "38", "40")]
NOISE, SEED, BAND_HZ, POINTS = 0.01, 2026, (5.0, 150.0), 500


def test_article():
    """The case, the fitted parameters, their true values (SI) and the test article's case."""
    case = load_case("atlas-fire")
    document = case.to_document()
    parameters = [parse_fit(path, case, document) for path in GENERATING]
    truth = [p.initial * factor for p, factor in zip(parameters, GENERATING.values(), strict=True)]
    article = case_from_document(case.name, case.source, trial_document(document, case, parameters, truth))
    return case, parameters, truth, article


def generating_lines() -> list[str]:
    """The generating parameters as the CSV's comments state them."""
    _, parameters, truth, _ = test_article()
    lines = ["synthetic modal survey of atlas-fire's test article (examples/atlas_fire_survey.py):"]
    for p, value in zip(parameters, truth, strict=True):
        what = f" ({p.meaning})" if p.meaning else ""
        lines.append(f"  {p.path}{what} = {value:.6g} {p.unit}".rstrip() + f" (case: {p.shown(p.initial)})")
    return lines


def write_survey() -> Path:
    _, _, _, article = test_article()
    survey = synthetic_survey(article, "prony", CHANNELS, band_hz=BAND_HZ, points=POINTS, noise=NOISE,
                              seed=SEED)  # fmt: skip
    return write_csv(survey, SURVEY, generating_lines())


def table() -> str:
    """README's update-run block: the update on the bundled survey against the generating values."""
    from response.measured import read_measured

    case, _, truth, _ = test_article()
    result = update(case, "prony", read_measured(SURVEY), list(GENERATING))
    rows = ["| field | case | generating | fitted ± 1σ | error / 1σ |", "|---|---|---|---|---|"]
    for p, v, s, t in zip(result.parameters, result.values, result.std, truth, strict=True):
        rows.append(f"| `{p.path}` | {p.initial:.6g} | {t:.6g} | {v:.6g} ± {s:.2g} | {(v - t) / s:+.2f} |")
    verdict = "identifiable" if result.identifiable else "not identifiable"
    rows.append("")
    rows.append(f"Cost {result.initial_cost:.4g} → {result.cost:.4g} in {result.evaluations} model builds; "
                f"{verdict}; residual level per channel {min(result.noise):.2%} to {max(result.noise):.2%} "
                "of its peak (the noise was 1 %).")  # fmt: skip
    return "\n".join(rows)


if __name__ == "__main__":
    print(f"wrote {write_survey()}")
    if "--update" in sys.argv:
        print(table())
