"""Atlas FUMs built once per test session (about 1 s each)."""

from __future__ import annotations

import pytest

from fmu_build.builder import build_fmu
from modal_model import load_case


@pytest.fixture(scope="session")
def atlas_fmus(tmp_path_factory):
    """assumption -> (FMU path, the TorsionStateSpace it was built from), default damping."""
    case = load_case("atlas-fire")
    folder = tmp_path_factory.mktemp("fmus")
    built = {}
    for assumption in case.assumptions():
        model = case.statespace(assumption)
        path = build_fmu(model, folder / f"{assumption}.fmu", case_name=case.name, attach_station="29")
        built[assumption] = (path, model)
    return built


@pytest.fixture(scope="session")
def native_fmus(tmp_path_factory):
    """assumption -> (native FMU path, model), built from the same models as `atlas_fmus` would be."""
    case = load_case("atlas-fire")
    folder = tmp_path_factory.mktemp("native")
    built = {}
    for assumption in case.assumptions():
        model = case.statespace(assumption)
        path = build_fmu(
            model, folder / f"{assumption}.fmu", case_name=case.name, attach_station="29", backend="native"
        )
        built[assumption] = (path, model)
    return built
