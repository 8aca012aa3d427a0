"""What every config section shares: the strict field types, the section config, and the one
formatter that turns a pydantic error into hsagait's one-line message (file, dotted field,
value and what is allowed)."""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Annotated, Any, Union

import annotated_types
from pydantic import ConfigDict, Field, Strict, ValidationError
from pydantic_core import ErrorDetails, PydanticCustomError

from hsagait.errors import ConfigError, did_you_mean

# YAML gives ints, floats, bools and strings: a number field takes an int or float (never a
# bool or "0.1"), a whole number only an int, a flag only true/false. NaN and inf are refused.
Number = Annotated[float, Strict(), Field(allow_inf_nan=False)]
Whole = Annotated[int, Strict()]
Flag = Annotated[bool, Strict()]
Text = Annotated[str, Strict(), Field(min_length=1)]
Pair = tuple[Number, Number]
Unit = Annotated[Number, Field(ge=0.0, le=1.0)]
Positive = Annotated[Number, Field(gt=0)]

# Every section is ``@dataclass(frozen=True, config=SECTION)`` (pydantic's): frozen and hashable,
# checked by pydantic also on ``dataclasses.replace``, refusing unknown keys.
SECTION = ConfigDict(extra="forbid")


def invalid(message: str, at: str = "") -> PydanticCustomError:
    """The error a validator raises for a rule pydantic cannot express (``at``: the field below
    the one validated that is at fault)."""
    return PydanticCustomError("config", "{message}", {"message": message, "at": at})


class Invalid(Exception):
    """A rule checked after validation (across sections) broken at field ``where``."""

    def __init__(self, where: str, message: str) -> None:
        super().__init__(message)
        self.where = where
        self.message = message


def config_error(source: str, where: str, message: str) -> ConfigError:
    """The one-line error hsagait shows for a bad config field."""
    return ConfigError(f"{source}: field '{where}': {message}")


def show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


_UNKNOWN = ("extra_forbidden", "unexpected_keyword_argument", "invalid_key")


def describe(error: ValidationError, root: type) -> tuple[str, str]:
    """The field (dotted path) and message of ``error``'s first problem, ``root`` being the
    class validated. Pydantic's own wording names neither the file nor both bounds of a range,
    so the message is hsagait's, built from the error type and the field's declaration."""
    errors = error.errors(include_url=False)
    first = min(errors, key=_rank)  # an unknown key first, then a list's length, as before
    kind, value, ctx, loc = first["type"], first["input"], first.get("ctx") or {}, first["loc"]
    where, (leaf, extra), parent, key = _walk(root, loc)
    got = f"got {show(value)}"
    if kind == "config":
        at = str(ctx.get("at", ""))
        return (f"{where}.{at}" if where and at else where or at), str(ctx["message"])
    where = where or "(top level)"
    if kind == "missing" and loc and isinstance(loc[-1], int):  # a fixed-length list
        size = len(typing.get_args(_unwrap(parent)[0]))
        return where.rsplit("[", 1)[0], f"expected {size} numbers, got {len(value)}"
    if kind == "missing":
        names = [
            str(e["loc"][-1])
            for e in errors
            if e["type"] == "missing" and e["loc"][:-1] == loc[:-1]
        ]
        return where.rpartition(".")[0] or "(top level)", f"missing field(s): {', '.join(names)}"
    if kind in _UNKNOWN:
        allowed = _fields(parent)
        return where, (
            f"unknown field{did_you_mean(where.rsplit('.', 1)[-1], allowed)}; "
            f"allowed: {', '.join(allowed)}"
        )
    base, metadata = _unwrap(leaf)
    metadata += extra
    number = "{:g}" if base is float else "{}"
    if kind in ("greater_than", "greater_than_equal", "less_than_equal"):
        low, high, above = _bounds(metadata)
        shown = number.format(value)
        if above is not None:
            return where, f"value {shown} must be greater than {number.format(above)}"
        if low is not None and high is not None:
            return where, f"value {shown} is outside [{number.format(low)}, {number.format(high)}]"
        return where, (
            f"value {shown} must be >= {number.format(low)}"
            if high is None
            else f"value {shown} must be <= {number.format(high)}"
        )
    if kind == "literal_error":
        options = typing.get_args(base)
        words = isinstance(value, str) and all(isinstance(a, str) for a in options)
        hint = did_you_mean(value, [str(a) for a in options]) if words else ""
        return where, f"value {show(value)}{hint} is not allowed; allowed: {ctx['expected']}"
    if kind in ("too_short", "too_long"):
        if ctx.get("field_type") == "Dictionary":
            return where, f"expected a non-empty mapping, {got}"
        return where, f"expected {ctx.get('min_length', ctx.get('max_length'))} numbers, " + (
            f"got {len(value)}" if isinstance(value, (list, tuple)) else got
        )
    messages = {
        "float_type": "expected a number",
        "finite_number": "expected a number",
        "int_type": "expected a whole number",
        "bool_type": "expected true or false",
        "string_type": "expected text",
        "string_too_short": "expected text",
        "tuple_type": "expected a list of " + ("numbers" if _items(base) is float else "names"),
        "list_type": "expected a list",
        "dict_type": "expected a mapping",
        "dataclass_type": "expected a mapping",
        "dataclass_args_type": "expected a mapping",
    }
    if key:
        return where, f"{messages.get(kind, 'not allowed')} as a key, {got}"
    return where, f"{messages.get(kind, first['msg'])}, {got}"


def change_error(error: ValidationError, root: type) -> ConfigError:
    """A run setting (``with_sim(seed=...)``) refused: the message names it as ``{field}`` for
    the CLI to show its flag."""
    where, message = describe(error, root)
    return ConfigError(f"{{{where}}}: {message}", fields=(where,))


# The walk below reads the declarations pydantic validated against: it renders the error's
# location as today's dotted path (dict keys after a dot, list items in brackets), and finds
# the field's own bounds, choices and the section's allowed keys for the message.
def _walk(root: Any, loc: tuple[int | str, ...]) -> tuple[str, tuple[Any, list[Any]], Any, bool]:
    path, tp, parent = "", root, root
    extra: list[Any] = []
    for i, part in enumerate(loc):
        if part == "[key]":
            return path, (typing.get_args(parent)[0], []), parent, True
        base, _ = _unwrap(tp)
        origin = typing.get_origin(base)
        parent = base
        extra = []
        if isinstance(part, str) and _fields(base):
            path = f"{path}.{part}" if path else part
            tp, extra = _field_type(base, part)
        elif origin is dict:
            path = f"{path}.{part}" if path else str(part)
            is_key = i + 1 < len(loc) and loc[i + 1] == "[key]"
            tp = base if is_key else typing.get_args(base)[1]
        elif origin is tuple:
            path = f"{path}[{part}]"
            args = typing.get_args(base)
            tp = args[0] if len(args) == 2 and args[1] is Ellipsis else args[int(part)]
        else:
            path, tp = (f"{path}.{part}" if path else str(part)), None
    return path, (tp, extra), parent, False


def _rank(error: ErrorDetails) -> int:
    """Which problem to report: an unknown key first, then a list of the wrong length (pydantic
    also says "too short" when an item is bad; that one goes last)."""
    kind, ctx, value = error["type"], error.get("ctx") or {}, error["input"]
    if kind in _UNKNOWN:
        return 0
    if kind == "missing" and error["loc"] and isinstance(error["loc"][-1], int):
        return 1
    if kind in ("too_short", "too_long"):
        size = len(value) if isinstance(value, (list, tuple, dict)) else -1
        fits = ctx.get("min_length", 0) <= size <= ctx.get("max_length", size)
        return 3 if fits else 1
    return 2


def _items(tp: Any) -> Any:
    """The base type of a list's items."""
    args = typing.get_args(tp)
    return _unwrap(args[0])[0] if args else None


def _fields(cls: Any) -> tuple[str, ...]:
    fields = dataclasses.fields(cls) if dataclasses.is_dataclass(cls) else ()
    return tuple(f.name for f in fields)


def _field_type(cls: Any, name: str) -> tuple[Any, list[Any]]:
    """A field's declared type and the constraints pydantic split off it."""
    info = getattr(cls, "__pydantic_fields__", {}).get(name)
    return (None, []) if info is None else (info.annotation, list(info.metadata))


def _unwrap(tp: Any) -> tuple[Any, list[Any]]:
    """``tp`` without Annotated and None (an optional field), and the constraints it carried."""
    metadata: list[Any] = []
    while True:
        if typing.get_origin(tp) is Annotated:
            tp, *extra = typing.get_args(tp)
            for item in extra:
                metadata.extend(getattr(item, "metadata", [item]))
        elif typing.get_origin(tp) in (Union, types.UnionType):
            rest = [a for a in typing.get_args(tp) if a is not type(None)]
            tp = rest[0]
        else:
            return tp, metadata


def _bounds(metadata: list[Any]) -> tuple[Any, Any, Any]:
    def get(kind: type, name: str) -> Any:
        return next((getattr(m, name) for m in metadata if isinstance(m, kind)), None)

    return (
        get(annotated_types.Ge, "ge"),
        get(annotated_types.Le, "le"),
        get(annotated_types.Gt, "gt"),
    )
