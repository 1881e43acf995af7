"""Atlas FMUs built once per test session (about 1 s each), from one set of models."""

from __future__ import annotations

import pytest

from fmu_build.builder import build_fmu
from modal_model import load_case
from tests.helpers import full_model


def _build(models, folder, backend):
    return {
        a: (
            build_fmu(m, folder / f"{a}.fmu", backend=backend),
            m,
        )
        for a, m in models.items()
    }


@pytest.fixture(scope="session")
def atlas_fmus(atlas_models, tmp_path_factory):
    """assumption -> (pythonfmu FMU path, the model it was built from)."""
    return _build(atlas_models, tmp_path_factory.mktemp("fmus"), "pythonfmu")


@pytest.fixture(scope="session")
def native_fmus(atlas_models, tmp_path_factory):
    """assumption -> (native FMU path, the same model as in `atlas_fmus`)."""
    return _build(atlas_models, tmp_path_factory.mktemp("native"), "native")


#: Ports of the examples (docs/FMU.md): roll-control torque and gyro at 19, the twist across the adapter.
PORT_OPTIONS = (
    ["roll_control_torque=19"],
    ["gyro_rate=rate:19", "gyro_angle=angle:19", "booster_accel=accel:24", "adapter_twist=twist:29,19"],
)


@pytest.fixture(scope="session")
def ported_fmus(tmp_path_factory):
    """backend -> (FMU path, model): atlas-fire elastic with two inputs and the port outputs."""
    case = load_case("atlas-fire").with_ports(*PORT_OPTIONS)
    model = full_model(case, "elastic")
    folder = tmp_path_factory.mktemp("ported")
    return {
        backend: (
            build_fmu(model, folder / f"{backend}.fmu", backend=backend),
            model,
        )
        for backend in ("pythonfmu", "native")
    }


@pytest.fixture(scope="session")
def fmi3_fmus(ported_fmus, tmp_path_factory):
    """version -> native FMU path of the same ported model, FMI 2.0 and FMI 3.0."""
    _, model = ported_fmus["native"]
    path = build_fmu(
        model,
        tmp_path_factory.mktemp("fmi3") / "v3.fmu",
        backend="native",
        fmi_version=3,
    )
    return {2: ported_fmus["native"][0], 3: path}
