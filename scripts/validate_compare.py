"""The tables of docs/VALIDATION.md section 6 from a fresh run of `make demo`'s comparison (the defaults of
`lvtorsion compare atlas-fire`): peaks per assumption and the sweep's worst cases.

    .venv/bin/python scripts/validate_compare.py
"""

from __future__ import annotations

from modal_model import load_case
from response.compare import Settings, run_comparison
from response.report.comparison import summary
from response.signals import Chug
from response.threads import limit_native_threads

ROWS = (
    "peak_attach_accel_rad_s2",
    "rms_attach_accel_rad_s2",
    "peak_propellant_interface_torque_n_m",
    "peak_propellant_interface_shear_stress_pa",
    "peak_propellant_twist_rad",
    "peak_twist_rad",
)
SWEPT = (
    "attach_accel",
    "propellant_interface_torque",
    "propellant_twist",
    "propellant_interface_shear_stress",
    "twist",
)


def main() -> None:
    limit_native_threads()
    data = summary(run_comparison(load_case("atlas-fire"), Chug(), Settings()))
    laws = list(data["assumptions"])
    print("| quantity | " + " | ".join(laws) + " |")
    print("|---|" + "---|" * len(laws))
    for row in ROWS:
        print(f"| {row} | " + " | ".join(f"{data['assumptions'][a][row]:.4g}" for a in laws) + " |")
    stations = []
    for a in laws:
        entry = data["assumptions"][a]
        twisted = entry["peak_propellant_twist_station"] if entry["peak_propellant_twist_rad"] > 0 else "-"
        stations.append(f"{twisted} / {entry['peak_propellant_interface_shear_stress_station']}")
    print("| slice of the peak twist / stress | " + " | ".join(stations) + " |")
    print("\nWorst case over the sweep (the even grid of 60 and the refinement around each resonance):\n")
    print("| output | " + " | ".join(laws) + " |")
    print("|---|" + "---|" * len(laws))
    for output in SWEPT:
        cells = []
        for a in laws:
            w = data["sweep"]["worst_case"][a][output]
            slice_ = f", slice {w['station']}" if w.get("station") and w["peak"] > 0 else ""
            cells.append("0" if w["peak"] == 0 else f"{w['peak']:.4g} at {w['at_hz']:.1f} Hz{slice_}")
        print(f"| {output} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
