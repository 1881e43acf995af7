"""A content-addressed cache of built FMUs: same model, same runtime, same tool version -> same file."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import fmu_build
from fmu_build.builder import build_fmu
from fmu_build.model_description import model_identifier
from modal_model import tool_version
from modal_model.statespace import zoh
from modal_model.statespace.model import TorsionStateSpace


def cache_dir() -> Path:
    """``$LVTORSION_CACHE`` or ``~/.cache/lvtorsion/fmus``."""
    root = os.environ.get("LVTORSION_CACHE") or Path.home() / ".cache" / "lvtorsion" / "fmus"
    return Path(root)


#: Everything that shapes an FMU besides the model: the builders, the runtimes, the C skeleton, and the
#: stepper that the pythonfmu FMU carries a copy of and the native builder decomposes the model with.
SOURCES = [
    *sorted(p for p in Path(fmu_build.__file__).parent.rglob("*") if p.suffix in (".py", ".c", ".h")),
    Path(zoh.__file__),
]


def model_key(model: TorsionStateSpace, backend: str = "pythonfmu") -> str:
    """SHA-256 over the matrices, names, units, the model's record (what produced it), every source of
    :mod:`fmu_build` (builders and runtimes: a fix to the modelDescription writer must not keep serving
    stale FMUs), backend and tool version."""
    digest = hashlib.sha256()
    digest.update(f"{model_identifier(model.case, model.assumption)}|{backend}|{tool_version()}".encode())
    digest.update(json.dumps(model.record(), sort_keys=True, default=str).encode())
    for source in SOURCES:
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    for name, array in sorted(model.arrays().items()):
        digest.update(name.encode())
        digest.update(array.tobytes())
    return digest.hexdigest()[:20]


def cached_fmu(model: TorsionStateSpace, backend: str = "pythonfmu") -> tuple[Path, bool]:
    """The FMU of `model`, built if absent. Returns (path, True if it came from the cache)."""
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    identifier = model_identifier(model.case, model.assumption)
    path = folder / f"{identifier}-{backend}-{model_key(model, backend)}.fmu"
    if path.is_file():
        return path, True
    build_fmu(model, path, backend=backend)
    return path, False
