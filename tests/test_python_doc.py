"""docs/PYTHON.md: its snippets run, in order, as a script would run them; its reference is the docstrings'
(scripts/python_reference.py); the public surface is exactly each package's ``__all__``, documented."""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import re
import runpy
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
DOC = ROOT / "docs" / "PYTHON.md"
REFERENCE = runpy.run_path(str(ROOT / "scripts" / "python_reference.py"))
PACKAGES = REFERENCE["PACKAGES"]


def snippets(path: Path = DOC) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", path.read_text(encoding="utf-8"), re.M | re.S)


def test_every_snippet_runs_in_order(tmp_path, monkeypatch, capsys):
    """One namespace, a fresh folder: each block builds on the ones above it, as in a notebook."""
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__python_doc__"}
    blocks = snippets()
    assert len(blocks) >= 8
    for k, code in enumerate(blocks):
        exec(compile(code, f"docs/PYTHON.md block {k + 1}", "exec"), namespace)
    out = capsys.readouterr().out
    # what the snippets claim, from their own output: the FMU equals the exact state space it was built from,
    # the loop closes stable, every law of the comparison and the study's statistics printed
    fmu_error = float(re.search(r"FMU against the state space: (\S+)", out).group(1))
    assert fmu_error < 1e-6 * abs(namespace["history"].outputs["attach_accel"]).max()
    assert "closed loop stable: True" in out
    assert all(f"{law} " in out for law in ("elastic", "viscoelastic", "prony", "rigid"))
    for written in ("bode.png", "atlas_fire_prony.fmu", "compare/report.md", "study/summary.json"):
        assert (tmp_path / written).stat().st_size > 0, written
    assert out.count("temperature: ") == 3  # the three refusals, one line each


def test_the_readme_s_snippet_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (code,) = snippets(ROOT / "README.md")
    exec(compile(code, "README.md", "exec"), {"__name__": "__readme__"})
    assert (tmp_path / "prony_bode.png").stat().st_size > 10_000


def test_the_reference_is_the_docstrings():
    text = DOC.read_text(encoding="utf-8")
    assert REFERENCE["document"](text) == text, (
        "docs/PYTHON.md is out of date: run scripts/python_reference.py"
    )


def _public():
    for package in PACKAGES:
        module = importlib.import_module(package)
        for name in module.__all__:
            yield package, name, getattr(module, name)


@pytest.mark.parametrize("package", PACKAGES)
def test_all_is_the_public_surface_and_no_name_hides_a_module(package):
    """Every name in ``__all__`` resolves, none is a submodule's name (importing that submodule would
    replace the function with the module), and ``dir`` lists them."""
    module = importlib.import_module(package)
    assert sorted(module.__all__) == list(module.__all__) and len(set(module.__all__)) == len(module.__all__)
    for name in module.__all__:
        assert getattr(module, name) is not None
        assert importlib.util.find_spec(f"{package}.{name}") is None, f"{package}.{name} is also a module"
        assert name in dir(module)
    with pytest.raises(AttributeError):
        module.not_a_public_name  # noqa: B018


@pytest.mark.parametrize(
    ("package", "name", "value"), list(_public()), ids=lambda v: v if isinstance(v, str) else ""
)
def test_every_public_callable_has_a_numpydoc_docstring(package, name, value):
    """A summary line; a function that takes parameters documents them (``Parameters``), a class that a
    script constructs its fields (``Parameters`` or ``Attributes``); result objects say they are one."""
    if not callable(value):
        return
    doc = inspect.getdoc(value) or ""
    assert doc and doc.split("\n")[0].strip(), f"{package}.{name} has no docstring"
    try:
        parameters = [p for p in inspect.signature(value).parameters if p != "self"]
    except ValueError:  # an exception type without its own __init__
        parameters = []
    if parameters and "result object" not in doc.split("\n\n")[0]:
        assert re.search(r"^(Parameters|Attributes)\n-+$", doc, re.M), (
            f"{package}.{name}: no Parameters section"
        )
