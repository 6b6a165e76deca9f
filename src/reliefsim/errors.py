"""Exceptions that the CLI turns into one-line messages and exit codes.

``InputError`` (exit status 2) is bad input: a scenario key, a ``--set``
override, a CLI option.  ``SolverFailure`` (exit status 3) is a run that
could not be completed; it carries whatever was computed before the failure.
"""

from __future__ import annotations

from typing import Any


class InputError(ValueError):
    """Bad input, reported as ``file: key = 'value': expected``.

    Parameters
    ----------
    key : str
        Dotted scenario key (``valve.spring_rate``) or option name.
    value : Any
        The offending value as the user wrote it.
    expected : str
        What was expected instead, in words.
    source : str, optional
        File name, or ``--set``, or another origin label.
    """

    exit_code = 2

    def __init__(self, key: str, value: Any, expected: str, source: str | None = None):
        self.key = key
        self.value = value
        self.expected = expected
        self.source = source
        super().__init__(self.message)

    @property
    def message(self) -> str:
        where = f"{self.source}: " if self.source else ""
        if self.value is _MISSING:
            return f"{where}{self.key}: {self.expected}"
        return f"{where}{self.key} = {self.value!r}: {self.expected}"

    def with_source(self, source: str) -> "InputError":
        if self.source is None:
            self.source = source
            self.args = (self.message,)
        return self


class _Missing:
    def __repr__(self) -> str:  # pragma: no cover - cosmetic
        return "<missing>"


_MISSING = _Missing()
MISSING = _MISSING


class SolverFailure(RuntimeError):
    """A transient that could not be completed.

    ``partial`` holds the :class:`reliefsim.result.Result` computed up to the
    failure (``complete`` is False), ``time`` and ``state`` where it failed.
    """

    exit_code = 3

    def __init__(self, message: str, time: float, state: Any, partial: Any = None):
        self.time = time
        self.state = state
        self.partial = partial
        super().__init__(message)
