"""Both backends' FMUs driven from a plain C host (no Python in the host) through many instantiate, set-up,
initialize, run, terminate, free cycles in one process: a simulator that re-runs a model (a batch, an
optimizer, a second run) does this. The pythonfmu binary once corrupted the host's heap at exit
(fmu_build.slave_template, guard_wrapper_teardown); valgrind checks every access of both FMUs' runs."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from fmu_build.builder import build_fmu
from modal_model import load_case
from response.run import run_statespace
from tests.fmu_build.libcosim import compile_c_host, unpack_for_c_host
from tests.helpers import full_model

CHAIN = "tests/cases/chain.toml"
STEP = 1e-3
STEPS = 100


@pytest.fixture(scope="module")
def chain_fmus(tmp_path_factory):
    """backend -> (unpacked FMU, model) of the chain case (small: a run under valgrind stays short)."""
    folder = tmp_path_factory.mktemp("c-host")
    model = full_model(load_case(CHAIN), "elastic")
    out = {}
    for backend in ("pythonfmu", "native"):
        path = build_fmu(model, folder / f"{backend}.fmu", backend=backend)
        out[backend] = (unpack_for_c_host(path, folder), model)
    return out, compile_c_host(folder)


def _inputs() -> np.ndarray:
    t = np.arange(STEPS) * STEP
    return 1e3 * np.sin(2 * np.pi * 25 * t)


def _cycles(fmu, host, cycles: int, prefix: tuple[str, ...] = ()) -> subprocess.CompletedProcess:
    command = [*prefix, *fmu.command(host, "cycles", repr(STEP), str(fmu.n_outputs), str(cycles))]
    return subprocess.run(
        command,
        input="\n".join(repr(float(v)) for v in _inputs()),
        capture_output=True,
        text=True,
        env=fmu.environment,
        timeout=240,
    )


@pytest.mark.parametrize("backend", ["pythonfmu", "native"])
def test_fifty_cycles_in_one_process_exit_cleanly_with_the_same_outputs(chain_fmus, backend):
    fmus, host = chain_fmus
    fmu, model = fmus[backend]
    run = _cycles(fmu, host, 50)
    assert run.returncode == 0, run.stderr[-400:]
    lines = run.stdout.splitlines()
    assert len(lines) == 50 and len(set(lines)) == 1  # bit for bit the same last step, every cycle
    last = np.array([float(x) for x in lines[0].split()])
    t = np.arange(STEPS + 1) * STEP
    reference = run_statespace(model, t, np.append(_inputs(), 0.0))
    expected = np.array([reference.outputs[name][-1] for name in model.output_units])
    scale = np.array([np.abs(v).max() for v in reference.outputs.values()])
    assert np.all(np.abs(last - expected) <= 1e-9 * scale)


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["pythonfmu", "native"])
def test_cycles_under_valgrind_touch_no_freed_or_foreign_memory(chain_fmus, backend):
    fmus, host = chain_fmus
    fmu, _ = fmus[backend]
    suppressions = f"--suppressions={__file__.rsplit('/', 1)[0]}/valgrind.supp"
    valgrind = ("valgrind", "--error-exitcode=9", "--undef-value-errors=no", suppressions)
    # Python's own allocator hides its blocks from valgrind; malloc makes every one visible.
    fmu.environment["PYTHONMALLOC"] = "malloc"
    run = _cycles(fmu, host, 2, valgrind)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "ERROR SUMMARY: 0 errors" in run.stderr
