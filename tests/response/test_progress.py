"""The progress bar: drawn on a terminal, silent in CI and when stderr is not a TTY."""

from __future__ import annotations

import io

from response.progress import Progress


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_draws_on_a_terminal(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    stream = FakeTerminal()
    bar = Progress(4, "compare", stream=stream)
    for _ in range(4):
        bar.advance(note="step")
    bar.close()
    text = stream.getvalue()
    assert "compare [" in text and "100%" in text and text.endswith("\n")


def test_silent_in_ci_and_without_a_terminal(monkeypatch):
    monkeypatch.setenv("CI", "true")
    stream = FakeTerminal()
    Progress(2, "x", stream=stream).advance()
    assert stream.getvalue() == ""
    monkeypatch.delenv("CI")
    plain = io.StringIO()
    bar = Progress(2, "x", stream=plain)
    bar.advance()
    bar.close()
    assert plain.getvalue() == ""
