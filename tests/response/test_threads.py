"""The native-thread policy, as threadpoolctl reports it inside a process that ran a command: one thread
unless the user set a thread variable, which then wins; a study's batch runs one thread whatever the
process has."""

from __future__ import annotations

import json
import os
import subprocess
import sys

PROBE = """
import json, sys
from threadpoolctl import threadpool_info
from response.cli import main
from response.threads import describe
code = main(["case", "atlas-fire"])
pools = [p["num_threads"] for p in threadpool_info()]
print(json.dumps({"code": code, "pools": pools, "describe": describe()}))
"""


def _probe(**env: str) -> dict:
    clean = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    out = subprocess.run(
        [sys.executable, "-c", PROBE], capture_output=True, text=True, env=clean | env, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_command_runs_with_one_native_thread():
    report = _probe()
    assert report["code"] == 0 and report["pools"] and set(report["pools"]) == {1}
    assert report["describe"] == {"native_threads": 1, "set_by": "lvtorsion's one-thread policy"}


def test_the_user_s_thread_variable_wins():
    report = _probe(OPENBLAS_NUM_THREADS="2", OMP_NUM_THREADS="2")
    assert max(report["pools"]) == 2
    assert report["describe"]["set_by"].startswith("environment: OMP_NUM_THREADS=2")


def test_a_study_batch_runs_one_thread_in_a_process_with_more():
    from threadpoolctl import threadpool_info, threadpool_limits

    from response.threads import one_thread

    with threadpool_limits(limits=2):
        with one_thread():
            inside = {p["num_threads"] for p in threadpool_info()}
        after = max(p["num_threads"] for p in threadpool_info())
    assert inside == {1} and after == 2
