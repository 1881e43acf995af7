"""A progress bar on a terminal; silent in CI and when stderr is not a TTY."""

from __future__ import annotations

import os
import sys


class Progress:
    """``Progress(total, label)``; call :meth:`advance` per unit of work, :meth:`close` at the end."""

    def __init__(self, total: int, label: str, *, stream=None):
        self.total = max(int(total), 1)
        self.done = 0
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() and not os.environ.get("CI")

    def advance(self, amount: int = 1, note: str = "") -> None:
        self.done = min(self.total, self.done + amount)
        if self.enabled:
            width = 30
            filled = round(width * self.done / self.total)
            bar = "#" * filled + "." * (width - filled)
            self.stream.write(f"\r{self.label} [{bar}] {100 * self.done // self.total:3d}% {note:<24.24}")
            self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
