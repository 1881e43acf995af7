"""Shared fixtures: the built-in geometries, the thread policy, a private FMU cache."""

from __future__ import annotations

import pytest

from modal_model import load_case
from tests.helpers import BUILTIN_GEOMETRIES


@pytest.fixture(params=BUILTIN_GEOMETRIES)
def builtin_cylinder(request):
    """The propellant (disc) cylinder of each built-in case."""
    return load_case(request.param).propellant


@pytest.fixture(scope="session")
def atlas_models():
    """assumption -> the full TorsionStateSpace of atlas-fire, default damping (built once per session)."""
    from tests.helpers import full_model

    case = load_case("atlas-fire")
    return {a: full_model(case, a) for a in case.assumptions()}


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
