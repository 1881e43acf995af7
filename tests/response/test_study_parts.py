"""A study saved batch by batch: interrupted at a random batch (Ctrl-C) or killed (SIGKILL) and resumed, it
gives the uninterrupted study's samples.csv byte for byte; a worker killed mid-study costs nothing; a
resume of another study is refused in one line."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from modal_model import load_case
from response.cli import main
from response.study.dispersion import batches, make_study, run_study
from tests.helpers import CHAIN

VARY = [
    "--vary", "propellant.shear_modulus=uniform(0.8 MPa, 1.2 MPa)",
    "--vary", "chug.frequency=normal(40 Hz, 3 Hz)",
]  # fmt: skip
SAMPLES = 40  # 20 batches of 2


def study(out: Path, *argv: str) -> int:
    return main(["dispersion", CHAIN, "--out", str(out), "--samples", str(SAMPLES), "--seed", "5",
                 "--duration", "0.5 s", "--scheduler", "synchronous", *VARY, *argv])  # fmt: skip


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> bytes:
    out = tmp_path_factory.mktemp("whole") / "d"
    assert study(out) == 0
    return (out / "samples.csv").read_bytes()


@given(stop=st.integers(1, len(batches(SAMPLES)) - 1))
@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_interrupted_at_a_random_batch_and_resumed_equals_the_uninterrupted(
    tmp_path_factory, uninterrupted, monkeypatch, capsys, stop
):
    out = tmp_path_factory.mktemp("cut") / "d"
    from response import progress

    real = progress.Progress.advance
    calls = []

    def advance(self, amount=1, note=""):
        calls.append(amount)
        if len(calls) == stop:
            raise KeyboardInterrupt
        real(self, amount, note)

    with monkeypatch.context() as patch:
        patch.setattr(progress.Progress, "advance", advance)
        assert study(out) == 130
    err = capsys.readouterr().err
    assert f"{stop} of {len(batches(SAMPLES))} batches saved" in err and "--resume" in err
    assert not (out / "samples.csv").exists() and len(list((out / "parts").iterdir())) == stop
    assert study(out, "--resume") == 0
    assert f"({stop * 2} samples read back)" in capsys.readouterr().out
    assert (out / "samples.csv").read_bytes() == uninterrupted
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resumed_samples"] == stop * 2


def test_killed_by_sigkill_and_resumed_equals_the_uninterrupted(tmp_path):
    """The command in a process of its own, killed once two batches are saved (a 20 µs step: 25,000 steps
    a sample, time to kill it); refused as a new study and as another one, resumed as itself."""
    out = tmp_path / "d"
    base = ["dispersion", CHAIN, "--samples", str(SAMPLES), "--seed", "5", "--duration", "0.5 s",
            "--scheduler", "synchronous", *VARY]  # fmt: skip
    slow = [*base, "--step", "2e-5 s"]
    process = subprocess.Popen([sys.executable, "-m", "response.cli", *slow, "--out", str(out)])
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((out / "parts").glob("batch-*.json"))) < 2:
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait()
    saved = len(list((out / "parts").glob("batch-*.json")))
    assert 2 <= saved < len(batches(SAMPLES)) and not (out / "samples.csv").exists()
    assert main([*slow, "--out", str(out)]) == 2  # a new study would lose the saved batches
    assert main([*base, "--out", str(out), "--resume"]) == 2  # another step
    assert main([*slow[:-6], *slow[-4:], "--out", str(out), "--resume"]) == 2  # one field fewer
    assert len(list((out / "parts").glob("batch-*.json"))) == saved
    assert main([*slow, "--out", str(out), "--resume"]) == 0
    assert main([*slow, "--out", str(tmp_path / "whole")]) == 0
    assert (out / "samples.csv").read_bytes() == (tmp_path / "whole" / "samples.csv").read_bytes()


def test_a_resume_of_another_study_is_refused_in_one_line(tmp_path, capsys):
    out = tmp_path / "d"
    assert study(out) == 0
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    capsys.readouterr()
    assert main(["dispersion", CHAIN, "--out", str(out), "--samples", str(SAMPLES), "--seed", "6",
                 "--duration", "0.5 s", "--scheduler", "synchronous", *VARY, "--resume"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--resume" in err and "seed 5" in err and "seed 6" in err
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    assert study(out, "--resume", "--force") == 2


def test_a_worker_killed_mid_study_costs_nothing(cluster):
    """SIGKILL to one of the cluster's two worker processes after the first batch: Dask runs its batches
    again elsewhere; the samples are the synchronous run's, none lost or counted twice."""
    from dask.distributed import Client

    chosen = make_study(load_case(CHAIN), VARY[1::2], samples=20, seed=9, overrides={"duration": 0.5})
    reference = run_study(chosen, "synchronous").samples
    with Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(count, saved):
        if not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    result = run_study(chosen, cluster, on_done=kill_one)
    assert killed and [s.index for s in result.samples] == list(range(20))
    assert [(s.inputs, s.peaks, s.states) for s in result.samples] == [
        (s.inputs, s.peaks, s.states) for s in reference
    ]
