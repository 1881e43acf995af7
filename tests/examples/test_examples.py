"""The worked examples run as a user would run them, and say what they claim."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).parents[2] / "examples"


def test_transient_with_fmpy_first_order_hold_beats_the_held_input(tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "transient_fmpy.py"), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    errors = {
        m[0]: float(m[1]) for m in re.findall(r"(zero|first)-order\s+hold.*error\s+([\d.]+) %", done.stdout)
    }
    assert set(errors) == {"zero", "first"}, done.stdout
    # A 40 Hz chug at a 5 ms master step: the held input lags half a step; the ramp follows the signal.
    assert errors["first"] < 0.5 * errors["zero"], errors
    assert (tmp_path / "transient_fmpy.png").stat().st_size > 10_000
