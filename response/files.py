"""Writing output files atomically: a failure or Ctrl-C never leaves a half-written file."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from modal_model import InputError


def check_writable(path: str | Path, field: str) -> Path:
    """Return `path` if its folder exists and is writable, else raise :class:`InputError`."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(field, f"folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise InputError(field, f"folder {str(folder)!r} is not writable")
    if path.is_dir():
        raise InputError(field, f"{str(path)!r} is a directory")
    return path


@contextlib.contextmanager
def atomic_path(path: str | Path, field: str = "output") -> Iterator[Path]:
    """Yield a temporary path beside `path`; on success it is renamed to `path`, on error removed."""
    target = check_writable(path, field)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent or ".")
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)
