"""The native FMU's sources under AddressSanitizer and UndefinedBehaviorSanitizer, driven by thousands of
random sequences of FMI calls, valid and invalid (tests/fmu_build/fmi_fuzz.c)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import fmpy
import pytest
from fmpy import read_model_description

#: FMI version -> (the host, the FMU's entry-point source it is linked with).
HOSTS = {2: ("fmi_fuzz.c", "fmi2.c"), 3: ("fmi3_fuzz.c", "fmi3.c")}
SEQUENCES = 3000


def compile_fuzz_host(fmu: Path, folder: Path, version: int = 2) -> Path:
    """The fuzz host linked with the FMU's own sources (entry points, skeleton, equations, model header)."""
    host, entry = HOSTS[version]
    sources = Path(fmpy.extract(str(fmu), unzipdir=str(folder / "src"))) / "sources"
    include = Path(fmpy.__file__).parent / "c-code"
    target = folder / f"fuzz{version}"
    command = [
        "cc", "-std=c99", "-g", "-O1", "-fno-omit-frame-pointer",
        "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
        "-Wall", "-Wextra", "-Werror",
        f"-I{include}", f"-I{sources}", f"-I{Path(__file__).parent}",
        str(Path(__file__).with_name(host)), *(str(sources / f) for f in (entry, "fmu.c", "model.c")),
        "-lm", "-o", str(target),
    ]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return target


def fuzz(fmu: Path, folder: Path, seed: int, version: int = 2) -> subprocess.CompletedProcess:
    host = compile_fuzz_host(fmu, folder, version)
    md = read_model_description(str(fmu))
    counts = [sum(v.causality == c for v in md.modelVariables) for c in ("input", "output")]
    env = dict(
        os.environ,
        ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1",
        UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1",
    )
    return subprocess.run(
        [str(host), md.guid, *map(str, counts), str(len(md.derivatives)), str(SEQUENCES), str(seed)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )


@pytest.mark.parametrize(("assumption", "seed"), [("elastic", 1), ("prony", 2)])
def test_random_call_sequences_find_nothing(native_fmus, tmp_path, assumption, seed):
    """Elastic: rigid roll and modal states; prony: the largest state (relaxation states). Any sanitizer
    report, leak, crash or broken promise fails the test with the host's own words."""
    done = fuzz(native_fmus[assumption][0], tmp_path, seed)
    assert done.returncode == 0, done.stderr[-4000:]
    assert done.stderr == "", done.stderr[-4000:]


def test_random_fmi3_call_sequences_find_nothing(fmi3_fmus, tmp_path):
    """The FMI 3.0 entry points (Model Exchange and co-simulation, two inputs) under the same sanitizers."""
    done = fuzz(fmi3_fmus[3], tmp_path, 3, version=3)
    assert done.returncode == 0, done.stderr[-4000:]
    assert done.stderr == "", done.stderr[-4000:]


@pytest.mark.parametrize("version", [2, 3])
def test_the_fuzz_host_reports_a_broken_promise(native_fmus, fmi3_fmus, tmp_path, version):
    """The hosts can fail: given another model's GUID every instantiation fails, and they say so. (Mutations
    of fmi2.c tried by hand, a removed NULL check, a leaked buffer, an unchecked NaN input, were caught by
    UBSan, the allocation count and the finite-output promise; for fmi3.c, a removed NULL check of
    fmi3DoStep's flags and a missing nValues check.)"""
    fmu = native_fmus["rigid"][0] if version == 2 else fmi3_fmus[3]
    host = compile_fuzz_host(fmu, tmp_path, version)
    done = subprocess.run(
        [str(host), "0" * 36, "1", "3", "4", "50", "3"], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 1 and "instantiation failed" in done.stderr
