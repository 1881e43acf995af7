"""Writing output files atomically: a failure or Ctrl-C never leaves a half-written file."""

from __future__ import annotations

import contextlib
import os
import shutil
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


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def readable(path: Path, folder: bool = False) -> None:
    """Give a temporary file or folder (mkstemp and mkdtemp make them private) the modes the user's umask
    gives any new one."""
    os.chmod(path, (0o777 if folder else 0o666) & ~_umask())


@contextlib.contextmanager
def atomic_path(path: str | Path, field: str = "output") -> Iterator[Path]:
    """Yield a temporary path beside `path`; on success it is renamed to `path`, on error removed."""
    target = check_writable(path, field)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent or ".")
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        readable(tmp_path)
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_folder(out_dir: Path, keep: tuple[str, ...] = ()) -> Iterator[Path]:
    """Yield an empty temporary folder beside `out_dir`; on success it replaces `out_dir` (the old one is
    removed only then), on any error or Ctrl-C it is removed and `out_dir` stays as it was. The entries
    `keep` of the old folder move into the new one (a study's saved batches)."""
    parent = out_dir.parent if str(out_dir.parent) else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.partial-", dir=parent))
    readable(tmp, folder=True)
    old = None
    moved: list[str] = []
    try:
        yield tmp
        for name in keep:
            if (out_dir / name).exists() and not (tmp / name).exists():
                (out_dir / name).rename(tmp / name)
                moved.append(name)
        if out_dir.exists():
            old = parent / f".{out_dir.name}.old-{os.getpid()}"
            out_dir.rename(old)
        tmp.rename(out_dir)
    except BaseException:
        if old is not None and old.exists() and not out_dir.exists():
            old.rename(out_dir)
        for name in moved:  # back where they were, before the temporary folder goes
            if (tmp / name).exists() and out_dir.is_dir():
                (tmp / name).rename(out_dir / name)
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
