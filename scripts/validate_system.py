"""Regenerate the system tables of docs/VALIDATION.md (sections 2 and 3; prints Markdown).

.venv/bin/python scripts/validate_system.py
"""

from __future__ import annotations

import numpy as np
from scipy import optimize

from modal_model import load_case
from modal_model.coupled.coupling import couple
from modal_model.coupled.system import Attachment, PropellantVehicle
from modal_model.units import parse_quantity
from modal_model.vehicle import Spring, Station, TorsionVehicle, uniform_shaft, vehicle_modes

#: These tables document the report's free-free synthesis (issue 3); the default basis: validate_basis.py.
FREE_FREE = "free-free"

TABLE_V = {
    "elastic": np.array([297, 322, 476, 502, 588, 696.0]),
    "viscoelastic": np.array([252, 382, 511, 696, 742, 886.0]),
    "rigid": np.array([252, 383, 511, 696, 742, 886.0]),
}


def cells(values, fmt="{:.1f}"):
    return ", ".join(fmt.format(v) for v in values)


def residuals(ours, report):
    return ", ".join(f"{100 * (o / r - 1):+.1f} %" for o, r in zip(ours, report, strict=True))


def elastic_modes(modes, n=6):
    return modes.omega[~modes.rigid][:n]


def atlas_variants(case):
    s = case.system
    vehicle = s.vehicle
    index = vehicle.index
    with_fuel = vehicle.with_added_inertia(
        {k: v - vehicle.inertias[index[k]] for k, v in case.tabulated_with_propellant.items()}
    )
    print("### Vehicle reconstruction: with-fuel vehicle alone against the Table V rigid column\n")
    print("| model | ω1..ω6 [rad/s] | residuals against Table V rigid |")
    print("|---|---|---|")
    rows = [("as reconstructed (case file), with-fuel column", with_fuel)]
    second = {str(n) for n in range(25, 41)}
    scaled = TorsionVehicle(
        tuple(
            Station(st.name, st.position, st.inertia * (100 if st.name in second else 1))
            for st in with_fuel.stations
        ),
        with_fuel.springs,
    )
    rows.append(("concluded part read with the first part's 1e6 multiplier", scaled))
    case_pairs = ({"35", "36"}, {"36", "37"}, {"37", "38"})
    rigid_case = TorsionVehicle(
        with_fuel.stations,
        tuple(
            Spring(x.a, x.b, x.stiffness * (1e4 if {x.a, x.b} in case_pairs else 1))
            for x in with_fuel.springs
        ),
    )
    rows.append(("motor case springs 35-36-37-38 made rigid", rigid_case))
    shifted = TorsionVehicle(
        with_fuel.stations,
        tuple(
            Spring("4", "20", x.stiffness)
            if {x.a, x.b} == {"20", "21"}
            else Spring("20", "21", x.stiffness)
            if {x.a, x.b} == {"4", "20"}
            else x
            for x in with_fuel.springs
        ),
    )
    rows.append(("junction 4-20 and row-20 values swapped (20.53 <-> 23.10)", shifted))
    for label, v in rows:
        w = vehicle_modes(v).omega[1:7]
        print(f"| {label} | {cells(w)} | {residuals(w, TABLE_V['rigid'])} |")
    print(
        "\nThe booster chain read 'spring to the row above' leaves station 24 unconnected (rejected by the "
        "vehicle model: disconnected network).\n"
    )

    print("### Table V: system frequencies [rad/s] for the three propellant assumptions\n")
    print("Default settings: 4 slices at 29, 36, 37, 38; 40 shear modes per slice; all 40 vehicle modes.\n")
    print("| assumption | model | ω1..ω6 | residuals against Table V |")
    print("|---|---|---|---|")
    for assumption in ("elastic", "viscoelastic", "rigid"):
        w = elastic_modes(couple(s, assumption, basis=FREE_FREE))
        print(f"| {assumption} | ours (default) | {cells(w)} | {residuals(w, TABLE_V[assumption])} |")
        print(f"| {assumption} | report | {cells(TABLE_V[assumption], '{:.0f}')} | |")
        w = elastic_modes(couple(s, assumption, propellant_modes=9, vehicle_modes_count=12, basis=FREE_FREE))
        print(
            f"| {assumption} | ours, report's 9 propellant / 12 vehicle modes | {cells(w)} | "
            f"{residuals(w, TABLE_V[assumption])} |"
        )
    rigid_table = vehicle_modes(with_fuel).omega[1:7]
    print(
        "| rigid | ours, with-fuel column as given (propellant inertia 3.8 % lower) | "
        f"{cells(rigid_table)} | "
        f"{residuals(rigid_table, TABLE_V['rigid'])} |"
    )
    print()

    print("### Elastic column: alternative attachments (the report's 'attachment station' is singular)\n")
    print("| attachment | elastic ω1..ω6 | residuals | rigid ω1..ω6 with the same attachment | residuals |")
    print("|---|---|---|---|---|")
    for label, atts in [("4 slices (default)", s.attachments)] + [
        (f"all propellant at {st}", (Attachment(st, 1.0),)) for st in ("29", "36", "37", "38")
    ]:
        sys = PropellantVehicle(s.propellant, vehicle, atts, "outer", s.viscoelastic)
        we, wr = (
            elastic_modes(couple(sys, "elastic", basis=FREE_FREE)),
            elastic_modes(couple(sys, "rigid", basis=FREE_FREE)),
        )
        print(
            f"| {label} | {cells(we)} | {residuals(we, TABLE_V['elastic'])} | {cells(wr)} | "
            f"{residuals(wr, TABLE_V['rigid'])} |"
        )
    print()


def convergence(case):
    s = case.system
    fe = couple(s, "elastic", method="fe", fe_elements=60)
    ref = fe.omega[1:9]
    print("### Convergence of the synthesis (elastic Atlas) to the FE reference\n")
    print(
        "FE reference (4 slices x 60 cubic elements, no modal truncation), ω1..ω8: "
        f"{cells(ref, '{:.3f}')} rad/s; "
        "40 and 60 elements agree to 1e-9.\n"
    )
    print(
        "| propellant modes per slice | vehicle modes | signed relative error of ω1..ω8 (max) | all above? |"
    )
    print("|---|---|---|---|")
    for n_p in (5, 9, 20, 40, 80, 160):
        for n_v in (12, 40):
            e = (
                couple(s, "elastic", propellant_modes=n_p, vehicle_modes_count=n_v, basis=FREE_FREE).omega[
                    1:9
                ]
                / ref
                - 1
            )
            print(f"| {n_p} | {n_v} | {e.max():.1e} | {bool(np.all(e > 0))} |")
    print()


def disc_shaft():
    inch = 0.0254
    neo, steel = load_case("disc-shaft-neoprene"), load_case("disc-shaft-steel")
    shaft = neo.document["vehicle"]["shaft"]

    def rig(x_disc, g, disc_case):
        stations, springs = uniform_shaft(
            100 * inch,
            1 * inch,
            parse_quantity(shaft["density"], "kg/m**3", "rho"),
            g,
            0.5 * inch,
            {"end_near": 0.0, "disc": x_disc, "end_far": 100 * inch},
        )
        collars = parse_quantity(disc_case.document["vehicle"]["lumped"][0]["inertia"], "kg*m**2", "collars")
        v = TorsionVehicle(tuple(stations), tuple(springs)).with_added_inertia({"disc": collars})
        return PropellantVehicle(disc_case.propellant, v, (Attachment("disc", 1.0),), "inner")

    print("### Disc station from the steel disc (fit) and the prediction of the neoprene disc\n")
    print("| brass G [psi] | disc station [in] | steel f1, f2 [Hz] | neoprene f1..f7 [Hz] |")
    print("|---|---|---|---|")
    for g_psi in (6.4e6, 5.6e6):
        g = g_psi * 6894.757293168
        x = optimize.brentq(
            lambda xd, g=g: (
                couple(rig(xd * inch, g, steel), "elastic", basis=FREE_FREE).frequency_hz[1] - 266.0
            ),
            0.5,
            22.0,
            xtol=1e-5,
        )
        fs = couple(rig(x * inch, g, steel), "elastic", basis=FREE_FREE).frequency_hz[1:3]
        fn = couple(rig(x * inch, g, neo), "elastic", basis=FREE_FREE).frequency_hz[1:8]
        print(f"| {g_psi:.2g} | {x:.2f} | {cells(fs)} | {cells(fn)} |")
    print(
        "\nThe ratio f2/f1 of the rigid steel disc does not depend on G; Table II's 741.7/266.5 = 2.78 "
        "would need the disc near 28 in and G = 4.7e6 psi, below published red brass (5.5-6.4e6 psi), "
        "so it is not used.\n"
    )

    print("### Table II with the case files (G = 6.4e6 psi, disc at 16.34 in)\n")
    analytical = np.array([100, 162, 224, 286, 348, 399.0])
    experimental = np.array([107, 162, 230, 278, 350, 424.0])
    fn = couple(neo.system, "elastic", basis=FREE_FREE).frequency_hz
    fn9 = couple(neo.system, "elastic", propellant_modes=9, basis=FREE_FREE).frequency_hz
    fe = couple(neo.system, "elastic", method="fe", fe_elements=60).frequency_hz
    print("| | mode 1 | report modes 1..6 = our modes 2..7 |")
    print("|---|---|---|")
    print(f"| ours (40 disc modes) | {fn[1]:.2f} | {cells(fn[2:8])} |")
    print(f"| ours (9 disc modes, as the report) | {fn9[1]:.2f} | {cells(fn9[2:8])} |")
    print(f"| FE reference | {fe[1]:.2f} | {cells(fe[2:8])} |")
    print(f"| report analytical | - | {cells(analytical, '{:.0f}')} |")
    print(f"| residual vs analytical | | {residuals(fn[2:8], analytical)} |")
    print(f"| report experimental | - | {cells(experimental, '{:.0f}')} |")
    print(f"| residual vs experimental | | {residuals(fn[2:8], experimental)} |")
    c = neo.propellant
    k = 4 * np.pi * c.shear_modulus * c.length / (1 / c.inner_radius**2 - 1 / c.outer_radius**2)
    v = neo.system.vehicle
    j_hub = v.total_inertia
    two_inertia = np.sqrt(k * (1 / j_hub + 1 / c.polar_inertia)) / (2 * np.pi)
    print(
        f"\nMode 1 check: the disc annulus as a shear spring K = 4πGl/(1/Ri² − 1/R0²) = {k:.4g} N·m/rad "
        f"between shaft+collars ({j_hub:.4g} kg·m²) and the disc ({c.polar_inertia:.4g} kg·m²): "
        f"{two_inertia:.2f} Hz.\n"
    )
    fs = couple(steel.system, "elastic", basis=FREE_FREE).frequency_hz[1:3]
    print(
        f"Steel disc: ours {cells(fs)} Hz; report analytical 266.5, 741.7; experimental 266, -; "
        f"residuals {residuals(fs, [266.5, 741.7])} (analytical), "
        f"{100 * (fs[0] / 266 - 1):+.2f} % (experimental, the fit).\n"
    )


if __name__ == "__main__":
    atlas = load_case("atlas-fire")
    atlas_variants(atlas)
    convergence(atlas)
    disc_shaft()
