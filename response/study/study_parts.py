"""A study saved batch by batch, so that a killed or interrupted study resumes where it stopped.

The output folder of a study holds, from its start, ``study.json`` (the study's fingerprint: everything
that decides its samples, :meth:`response.study.dispersion.Study.fingerprint`) and ``parts/``, one JSON file
per finished batch, each written to a temporary name and renamed (a crash never leaves half a part). JSON
keeps every float exactly (Python writes the shortest repr that reads back to the same double), so a resumed
study's samples.csv is the uninterrupted one's byte for byte. The final files are written over them at the end
(:func:`response.study.dispersion_report.write_dispersion`), the parts kept beside them.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from modal_model import InputError

from ..files import readable
from ..report.comparison import MARKER, check_output_dir

MANIFEST = "study.json"
PARTS = "parts"
#: What the study folder keeps when its final files replace it.
KEPT = (MANIFEST, PARTS)


def _describe(key: str, value: object) -> str:
    text = json.dumps(value, sort_keys=True)
    return f"{key} {text if len(text) < 60 else text[:57] + '...'}"


def _batches_of(manifest: Path) -> int:
    try:
        return int(json.loads(manifest.read_text()).get("batches", 0))
    except (OSError, ValueError, TypeError, AttributeError):
        return 0  # not a manifest we can read: not a study to protect


class PartStore:
    """The saved batches of one study in its output folder (:func:`open_store`); a new study's folder is
    made by :meth:`begin`, once the engine runs (a study that cannot start leaves nothing)."""

    def __init__(self, folder: Path, batches: int, fingerprint: dict | None = None):
        self.folder = folder
        self.batches = batches
        self._new = fingerprint

    def begin(self) -> None:
        """Make a new study's folder: its fingerprint, an empty parts folder (a finished study's old parts
        removed); nothing for a resumed one."""
        if self._new is None:
            return
        folder, parts = self.folder, self.folder / PARTS
        folder.mkdir(parents=True, exist_ok=True)
        if parts.is_dir():
            for old in parts.glob("batch-*.json"):
                old.unlink()
        parts.mkdir(exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{MANIFEST}.", dir=folder)
        with os.fdopen(fd, "w") as handle:
            json.dump(self._new, handle, indent=1, sort_keys=True)
        readable(Path(tmp))
        os.replace(tmp, folder / MANIFEST)
        (folder / MARKER).write_text("created by lvtorsion dispersion\n")
        self._new = None

    def _path(self, batch: int) -> Path:
        return self.folder / PARTS / f"batch-{batch:06d}.json"

    def saved(self) -> dict[int, list[dict]]:
        """Batch number -> its samples (as :meth:`save` wrote them), for every batch saved so far."""
        if self._new is not None:
            return {}
        found = {}
        for batch in range(self.batches):
            path = self._path(batch)
            if path.exists():
                found[batch] = json.loads(path.read_text())
        return found

    def save(self, batch: int, samples: list[dict]) -> None:
        """Write one finished batch atomically."""
        path = self._path(batch)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        with os.fdopen(fd, "w") as handle:
            json.dump(samples, handle)
        readable(Path(tmp))
        os.replace(tmp, path)


def open_store(
    folder: str | Path, fingerprint: dict, batches: int, *, resume: bool, force: bool
) -> PartStore:
    """The study's store in `folder`, checked before any work is done.

    A new study (`resume` False) refuses a folder that holds an unfinished study unless `force` (its saved
    batches would be lost) and starts with no saved batch; ``--resume`` needs a folder with a study whose
    fingerprint is `fingerprint` (else one line names the first difference).
    """
    folder = Path(folder)
    manifest = folder / MANIFEST
    if resume:
        if force:
            raise InputError("--resume", "continues a saved study; --force starts it over: give one")
        if not manifest.exists():
            raise InputError("--resume", f"{str(folder)!r} holds no saved study ({MANIFEST} is missing)")
        try:
            saved = json.loads(manifest.read_text())
        except (OSError, ValueError) as exc:
            raise InputError("--resume", f"cannot read {manifest}: {exc}") from None
        for key in fingerprint.keys() | saved.keys():
            if saved.get(key) != fingerprint.get(key):
                raise InputError(
                    "--resume",
                    f"{str(folder)!r} holds a study with {_describe(key, saved.get(key))}; this one has "
                    f"{_describe(key, fingerprint.get(key))} (the same case, seed, fields, samples and "
                    "options resume; --force starts over)",
                )
        return PartStore(folder, batches)
    check_output_dir(folder, force)
    parts = folder / PARTS
    count = len(list(parts.glob("batch-*.json"))) if parts.is_dir() else 0
    if manifest.exists() and not force and count < _batches_of(manifest):
        raise InputError(
            "out",
            f"{str(folder)!r} holds an unfinished study ({count} batches saved): --resume continues it, "
            "--force starts over",
        )
    return PartStore(folder, batches, fingerprint)
