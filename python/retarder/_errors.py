"""The exceptions of :mod:`retarder`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, List, Mapping, Optional


@dataclass(frozen=True)
class ErrorDetail:
    """One problem of a scenario: which key, what is wrong, and where it was written."""

    #: The key path, e.g. ``vehicle.mass_kg`` or ``route.segments[2].grade_percent`` (None for
    #: a syntax error or an unreadable file).
    key: Optional[str]
    #: What is wrong and what was expected.
    message: str
    #: The scenario file (``<toml>`` for TOML text, ``<dict>`` for a dict), if it came from one.
    file: Optional[str] = None
    #: 1-based line in that file, if known.
    line: Optional[int] = None
    #: 1-based column in that file, if known.
    column: Optional[int] = None
    #: The override (``key=value``) it came from, if it came from one.
    override: Optional[str] = None


class ScenarioError(ValueError):
    """A scenario that cannot be loaded: a syntax error, an unknown key, a value out of range,
    a rule between parameters broken. ``str(e)`` is what ``retarder check`` prints (one line
    per problem, with file, line:column and key path); ``e.errors`` has them as
    :class:`ErrorDetail` values."""

    def __init__(self, message: str, errors: Iterable[Mapping[str, Any]] = ()) -> None:
        super().__init__(message)
        self.errors: List[ErrorDetail] = [ErrorDetail(**dict(e)) for e in errors]

    @property
    def keys(self) -> List[str]:
        """The key paths of the problems (those that have one)."""
        return [e.key for e in self.errors if e.key is not None]


class SimulationError(RuntimeError):
    """A run that failed after its scenario was accepted (the integrator gave up, a tool's
    computation failed); the message says when and why."""
