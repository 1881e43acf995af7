"""The native FMU's sources under AddressSanitizer and UndefinedBehaviorSanitizer, driven by thousands of
random sequences of FMI calls, valid and invalid (tests/fmu_build/fmi_fuzz.c)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import fmpy
import pytest
from fmpy import read_model_description

HOST = Path(__file__).with_name("fmi_fuzz.c")
SEQUENCES = 3000


def compile_fuzz_host(fmu: Path, folder: Path) -> Path:
    """The fuzz host linked with the FMU's own sources (skeleton, equations, generated header)."""
    sources = Path(fmpy.extract(str(fmu), unzipdir=str(folder / "src"))) / "sources"
    include = Path(fmpy.__file__).parent / "c-code"
    target = folder / "fmi_fuzz"
    command = [
        "cc", "-std=c99", "-g", "-O1", "-fno-omit-frame-pointer",
        "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
        "-Wall", "-Wextra", "-Werror",
        f"-I{include}", f"-I{sources}",
        str(HOST), *(str(sources / f) for f in ("fmi2.c", "fmu.c", "model.c")), "-lm", "-o", str(target),
    ]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return target


@pytest.mark.parametrize(("assumption", "seed"), [("elastic", 1), ("prony", 2)])
def test_random_call_sequences_find_nothing(native_fmus, tmp_path, assumption, seed):
    """Elastic: rigid roll and modal states; prony: the largest state (relaxation states). Any sanitizer
    report, leak, crash or broken promise fails the test with the host's own words."""
    fmu = native_fmus[assumption][0]
    host = compile_fuzz_host(fmu, tmp_path)
    md = read_model_description(str(fmu))
    counts = [sum(v.causality == c for v in md.modelVariables) for c in ("input", "output")]
    env = dict(
        os.environ,
        ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1",
        UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1",
    )
    done = subprocess.run(
        [str(host), md.guid, *map(str, counts), str(len(md.derivatives)), str(SEQUENCES), str(seed)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-4000:]
    assert done.stderr == "", done.stderr[-4000:]


def test_the_fuzz_host_reports_a_broken_promise(native_fmus, tmp_path):
    """The host can fail: given another model's GUID every instantiation fails, and it says so. (Mutations
    of fmi2.c tried by hand, a removed NULL check, a leaked buffer, an unchecked NaN input, were caught by
    UBSan, the allocation count and the finite-output promise.)"""
    fmu = native_fmus["rigid"][0]
    host = compile_fuzz_host(fmu, tmp_path)
    done = subprocess.run(
        [str(host), "0" * 36, "1", "3", "4", "50", "3"], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 1 and "instantiation failed" in done.stderr
