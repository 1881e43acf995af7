"""A progress bar on a terminal, with the rate and the time left; silent in CI and when stderr is not a
TTY."""

from __future__ import annotations

import os
import sys
import time


def _clock(seconds: float) -> str:
    seconds = max(0, round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class Progress:
    """``Progress(total, label)``; call :meth:`advance` per unit of work, :meth:`close` at the end.

    With `unit` (e.g. "samples") the bar shows the rate and the time left, from the work done in this run
    (:meth:`skip` counts work done before, such as a resumed study's saved batches, without a rate).
    """

    def __init__(self, total: int, label: str, *, unit: str = "", stream=None):
        self.total = max(int(total), 1)
        self.done = 0
        self.skipped = 0
        self.label = label
        self.unit = unit
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() and not os.environ.get("CI")
        self.start = time.monotonic()

    def rate(self) -> float:
        """Units per second in this run."""
        elapsed = time.monotonic() - self.start
        return (self.done - self.skipped) / elapsed if elapsed > 0 else 0.0

    def skip(self, amount: int) -> None:
        self.skipped += amount
        self.advance(amount)

    def advance(self, amount: int = 1, note: str = "") -> None:
        self.done = min(self.total, self.done + amount)
        if not self.enabled:
            return
        if self.unit and self.done > self.skipped:
            rate = self.rate()
            left = (self.total - self.done) / rate if rate > 0 else 0.0
            note = f"{self.done}/{self.total} {self.unit}, {rate:.1f}/s, {_clock(left)} left"
        width = 30
        filled = round(width * self.done / self.total)
        bar = "#" * filled + "." * (width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {100 * self.done // self.total:3d}% {note:<44.44}")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
