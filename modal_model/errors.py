"""The one exception type for bad user input.

Every validation failure names the offending field and what is allowed, so the command line can
print it as one line and exit with code 2.
"""

from __future__ import annotations


class InputError(ValueError):
    """Invalid input: a case file value, a constructor argument or a command-line option.

    Parameters
    ----------
    field : str
        Dotted name of the offending field, e.g. ``propellant.inner_radius``.
    message : str
        What is wrong and what is allowed.
    """

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}")


class ToolchainError(RuntimeError):
    """The machine lacks a tool a command needs (a C compiler), or the tool failed: not bad input.

    The command line reports it in one line with its own exit code (3).
    """


def require(value: object, kind: type | tuple[type, ...], field: str, what: str) -> None:
    """InputError naming `field` unless `value` is a `kind`; `what` says what is allowed, e.g. ``"a Case
    (load_case)"``: a script that passes the wrong object hears it in one line, not from deep inside."""
    if not isinstance(value, kind):
        raise InputError(field, f"must be {what}; got {value!r}")


def did_you_mean(value: object, allowed) -> str:
    """``"; did you mean 'x'?"`` for the closest of `allowed` to a mistyped `value`, or ``""``."""
    import difflib

    close = difflib.get_close_matches(str(value), [str(a) for a in allowed], n=1)
    return f"; did you mean {close[0]!r}?" if close else ""
