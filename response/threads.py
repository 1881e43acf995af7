"""One process-wide policy for native threads: BLAS and OpenMP pools run one thread.

All of lvtorsion's dense algebra is on matrices of a few hundred rows: a BLAS thread pool costs more in
hand-offs than it gains, and on a shared 2-core machine its spinning threads fight every other process
(``make demo`` 52-81 s with OpenBLAS's default threads under load, 14 s with one). One thread also makes
results independent of the machine's core count and of the engine a study runs on (a Dask worker and the
client then compute bit for bit the same). A user who sets one of the usual environment variables keeps
what they set. threadpoolctl does the limiting: it reaches every BLAS and OpenMP runtime loaded.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

from threadpoolctl import threadpool_info, threadpool_limits

#: The environment variables with which a user sets native thread counts; any one of them wins.
THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
)


def user_setting() -> dict[str, str]:
    """The thread variables the user set in the environment."""
    return {name: os.environ[name] for name in THREAD_VARIABLES if os.environ.get(name)}


def limit_native_threads() -> None:
    """Limit every loaded BLAS and OpenMP pool to one thread, unless the user set a thread variable.

    For the command line: call once at start; the limit holds for the process.
    """
    if not user_setting():
        threadpool_limits(limits=1)


@contextlib.contextmanager
def one_thread() -> Iterator[None]:
    """One BLAS and OpenMP thread inside the block whatever the environment says (a study's samples:
    bit for bit the same on every engine)."""
    with threadpool_limits(limits=1):
        yield


def describe() -> dict:
    """What the process runs with (for the records of an answer): threads per pool and who set them."""
    threads = max((p["num_threads"] for p in threadpool_info()), default=1)
    given = user_setting()
    if given:
        source = "environment: " + ", ".join(f"{k}={v}" for k, v in given.items())
    else:
        source = "lvtorsion's one-thread policy" if threads == 1 else "the libraries' defaults"
    return {"native_threads": threads, "set_by": source}
