"""Atlas FMUs built once per test session (about 1 s each), from one set of models."""

from __future__ import annotations

import pytest

from fmu_build.builder import build_fmu
from modal_model import load_case


@pytest.fixture(scope="session")
def atlas_models():
    """assumption -> TorsionStateSpace of atlas-fire, default damping."""
    case = load_case("atlas-fire")
    return {a: case.statespace(a) for a in case.assumptions()}


def _build(models, folder, backend):
    return {
        a: (
            build_fmu(m, folder / f"{a}.fmu", case_name="atlas-fire", attach_station="29", backend=backend),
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
