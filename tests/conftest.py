"""Shared fixtures: the built-in geometries and an independent quadrature."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import load_case

BUILTIN_GEOMETRIES = ("atlas-fire", "disc-shaft-neoprene", "disc-shaft-steel")

#: The output signals of the atlas-fire models, in contract order (shared with the FMUs).
ATLAS_SLICES = ("29", "36", "37", "38")
CONTRACT_OUTPUTS = [
    "attach_angle",
    "attach_rate",
    "attach_accel",
    "booster_angle",
    "twist",
    "propellant_interface_torque",
    *(f"propellant_twist_{s}" for s in ATLAS_SLICES),
    *(f"propellant_interface_torque_{s}" for s in ATLAS_SLICES),
    *(f"propellant_interface_shear_stress_{s}" for s in ATLAS_SLICES),
]


@pytest.fixture(params=BUILTIN_GEOMETRIES)
def builtin_cylinder(request):
    """The propellant (disc) cylinder of each built-in case."""
    return load_case(request.param).propellant


def atlas_with_input_at(station: str):
    """atlas-fire with the input torque at another station (at the attachment, 29, outputs feed through)."""
    import dataclasses

    case = load_case("atlas-fire")
    return dataclasses.replace(case, signals=dataclasses.replace(case.signals, input_station=station))


def gauss_legendre(a: float, b: float, n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of an n-point Gauss–Legendre rule on [a, b]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return a + 0.5 * (b - a) * (x + 1.0), 0.5 * (b - a) * w


@pytest.fixture(scope="session", autouse=True)
def one_native_thread():
    """The command line's thread policy for the tests that call the library in this process."""
    from response.threads import limit_native_threads

    limit_native_threads()


@pytest.fixture(scope="session", autouse=True)
def private_fmu_cache(tmp_path_factory):
    """Keep the tests' FMUs out of the user's cache (and start every session cold)."""
    import os

    os.environ["LVTORSION_CACHE"] = str(tmp_path_factory.mktemp("fmu-cache"))
