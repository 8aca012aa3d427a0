"""Domain errors. Library code raises these; only the CLI turns them into messages and exit codes.

Every message is one line that names the file, field or value at fault and what is allowed.
A message names a run setting by its field name in braces (``{cycles}``) and lists it in
``fields``: ``str(error)`` shows the field name, and the CLI shows the command-line flag that
sets it, so the library never needs to know the command line.
"""

from __future__ import annotations

import difflib
import re
import shlex
from collections.abc import Iterable, Mapping
from enum import Enum
from typing import TypeVar


class HsagaitError(Exception):
    """Base of every error hsagait reports to the user."""

    def __init__(self, message: str, *, fields: Iterable[str] = ()) -> None:
        self.template = message
        self.fields = tuple(fields)
        super().__init__(self.render())

    def render(self, names: Mapping[str, str] | None = None) -> str:
        """The message with each ``{field}`` shown as ``names[field]`` (default: the field)."""
        text = self.template
        for name in self.fields:
            text = text.replace("{" + name + "}", (names or {}).get(name, name))
        return text


class ConfigError(HsagaitError):
    """The robot config is missing, unreadable or invalid."""


class GaitError(HsagaitError):
    """A gait file or gait value is invalid."""


class RigError(HsagaitError):
    """The rig (robot, camera or clock) cannot be built or used."""


class TagNotVisible(RigError):
    """A tag needed for a pose was not seen."""


class SearchError(HsagaitError):
    """A search or its log cannot proceed."""


class HardwareError(RigError):
    """The servo link failed."""


class TrackingError(RigError):
    """The camera or tracker failed."""


class TraceError(HsagaitError):
    """A path or trace cannot proceed."""


def did_you_mean(value: str, allowed: Iterable[str]) -> str:
    """Return ' (did you mean 'x'?)' for the closest allowed name, or ''."""
    match = difflib.get_close_matches(value, list(allowed), n=1, cutoff=0.5)
    return f" (did you mean '{match[0]}'?)" if match else ""


class Choice(str, Enum):
    """One of a closed set of names the user picks from (a trace's controller, its placement,
    ...). A member is its name as a ``str``: the same on the command line, in files and in
    messages (``str()`` and f-strings give the name, on every Python)."""

    def __str__(self) -> str:
        return str(self.value)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Every name, in definition order (for messages and help text)."""
        return tuple(str(member.value) for member in cls)

    @classmethod
    def lookup(cls: type[_C], name: object) -> _C | None:
        """The member called ``name``, or None when there is none."""
        try:
            return cls(name)
        except ValueError:
            return None

    @classmethod
    def parse(cls: type[_C], name: str, field: str, error: type[HsagaitError]) -> _C:
        """The member called ``name``; else ``error`` naming the setting ``{field}`` (a
        choice of ``field``: "{field}: unknown FIELD 'x' (did you mean 'y'?); allowed: ...")."""
        member = cls.lookup(name)
        if member is None:
            allowed = cls.names()
            raise error(
                f"{{{field}}}: unknown {field} '{name}'{did_you_mean(name, allowed)}; "
                f"allowed: {choices(allowed)}",
                fields=(field,),
            )
        return member


_C = TypeVar("_C", bound=Choice)


def choices(allowed: Iterable[str]) -> str:
    """Format allowed names for a message: 'a', 'b' or 'c'."""
    names = [f"'{a}'" for a in allowed]
    if len(names) <= 1:
        return "".join(names)
    return ", ".join(names[:-1]) + " or " + names[-1]


def check_whole(field: str, value: object, error: type[HsagaitError]) -> int:
    """Raise ``error`` ("<field>: value V must be a whole number >= 1") unless ``value`` is one."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise error(f"{{{field}}}: value {value!r} must be a whole number >= 1", fields=(field,))
    return value


_FIELD = re.compile(r"\{[a-z_]+\}")


def command_line(*words: object) -> str:
    """A command for a message to suggest, in backticks: ``hsagait`` and ``words``, each
    quoted for the shell where it needs it, so that pasting it runs it (a path with spaces or
    non-ASCII letters stays one word). A word ``{field}`` (listed in the error's ``fields``)
    is left for the CLI, which shows it as the flag of the command the line names (every
    such line is parsed by tests/test_cli_hints.py)."""
    shown = [w if _FIELD.fullmatch(w) else shlex.quote(w) for w in map(str, words)]
    return "`" + " ".join(["hsagait", *shown]) + "`"
