"""What starting costs (issue 30, item 5): ``import modal_model`` loads no plotting, control or study
library, loading a case none either, the FMU runtime's stepper needs numpy alone, and the command line's
``--help`` and ``--version`` load nothing of the physics. Each in a fresh interpreter."""

from __future__ import annotations

import subprocess
import sys

import pytest

HEAVY = ("matplotlib", "control", "dask", "distributed", "skfem", "slycot", "fmpy", "pythonfmu")


def _loaded(code: str) -> set[str]:
    """Every module a fresh interpreter has after `code`, and every package root among them."""
    probe = f"{code}\nimport sys\nprint(' '.join(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    names = set(result.stdout.split())
    return names | {n.split(".")[0] for n in names}


@pytest.mark.parametrize(
    ("code", "absent"),
    [
        ("import modal_model", (*HEAVY, "numpy", "scipy", "pint")),
        ("import modal_model.statespace.zoh", (*HEAVY, "scipy", "pint")),  # what an FMU's runtime imports
        ("from modal_model import load_case; load_case('atlas-fire').system", HEAVY[:2] + HEAVY[4:]),
        ("from response.cli import build_parser; build_parser(['--help'])", (*HEAVY, "numpy", "scipy")),
        ("import response, fmu_build", (*HEAVY, "numpy", "scipy", "pint")),  # a script's first line
        ("import response.report.plots", HEAVY[1:]),  # every figure a command draws: matplotlib alone
        # a script's transient: no FMU library, no Dask cluster (python-control and its matplotlib come with
        # the models, dask with pint)
        (
            "from response import Chug, transient_response; from modal_model import *;"
            "model = torsion_model(load_case('atlas-fire'), 'rigid', ModelOptions(reduction='none'));"
            "transient_response(model, Chug())",
            ("distributed", "fmpy", "pythonfmu"),
        ),
    ],
)
def test_what_an_import_loads(code, absent):
    loaded = _loaded(code)
    assert not loaded & set(absent), sorted(loaded & set(absent))


HELP = """import sys
sys.argv = ["lvtorsion", "{flag}"]
from response.cli import main
try:
    main()
except SystemExit:
    pass"""


@pytest.mark.parametrize("flag", ["--help", "--version"])
def test_help_and_version_answer_without_the_physics(flag):
    loaded = _loaded(HELP.format(flag=flag))
    assert "numpy" not in loaded and "modal_model.case" not in loaded and "response.compare" not in loaded
