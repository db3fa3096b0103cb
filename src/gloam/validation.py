"""One-line messages for pydantic's validation errors: the source, the key
path as a scene file spells it, what was expected, and a suggestion for a
mistyped key. Shared by the scene files and the models built in Python."""

from __future__ import annotations

import difflib
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

_LIGHT_TAGS = ("ambient", "directional", "point", "spot")


_TYPE_NAMES = ("float", "int", "str", "bool")
_TYPE_PREFIXES = ("tuple[", "list[", "function-")


def _is_type_part(part: Any) -> bool:
    """pydantic names union members in ``loc`` ('float', 'tuple[float, ...]')."""
    return isinstance(part, str) and (part in _TYPE_NAMES or part.startswith(_TYPE_PREFIXES))


#: the longest key or value a message repeats (a 70 KB key is cut, not echoed)
CLIP = 80


def clip(text: str, limit: int = CLIP) -> str:
    """``text`` cut to about ``limit`` characters, saying how much was left out."""
    if len(text) <= limit:
        return text
    return f"{text[: limit - 20]}... ({len(text)} characters)"


def _key_path(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif (part in _LIGHT_TAGS and out.startswith("lights[")) or _is_type_part(part):
            continue  # pydantic's union member names, not keys of the file
        else:
            out += ("." if out else "") + clip(str(part))
    return out


class _Clipped:
    """A value whose repr is clipped (messages print ``got {value!r}``)."""

    def __init__(self, value: Any) -> None:
        self.text = clip(repr(value))

    def __repr__(self) -> str:
        return self.text


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic model classes an annotation refers to (through list, Union, Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    out: list[type[BaseModel]] = []
    for arg in typing.get_args(annotation):
        out.extend(_models_in(arg))
    return out


def _tag_of(model: type[BaseModel]) -> str | None:
    field = model.model_fields.get("type")
    return field.default if field is not None and isinstance(field.default, str) else None


def _fields_at(loc: tuple, root: type[BaseModel]) -> list[str]:
    """The key names valid at ``loc`` (the path of a table in the file, from ``root``)."""
    models: list[type[BaseModel]] = [root]
    for part in loc:
        if isinstance(part, int):
            continue
        tagged = [m for m in models if _tag_of(m) == part]
        if tagged:  # pydantic's discriminator tag picks one union member
            models = tagged
            continue
        nxt: list[type[BaseModel]] = []
        for m in models:
            if part in m.model_fields:
                nxt.extend(_models_in(m.model_fields[part].annotation))
        models = nxt
    names: set[str] = set()
    for m in models:
        names.update(f for f, info in m.model_fields.items() if not info.exclude)
    return sorted(names)


def _suggest(loc: tuple, root: type[BaseModel]) -> str:
    close = difflib.get_close_matches(str(loc[-1]), _fields_at(loc[:-1], root), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


_EXPECTED = {
    "float_parsing": "expected a number",
    "finite_number": "expected a finite number",
    "float_type": "expected a number",
    "int_parsing": "expected an integer",
    "int_type": "expected an integer",
    "int_from_float": "expected an integer",
    "bool_parsing": "expected true or false",
    "bool_type": "expected true or false",
    "string_type": "expected a string",
    "tuple_type": "expected a list of 3 numbers",
    "list_type": "expected a list",
    "too_short": "expected a list of 3 numbers",
    "too_long": "expected a list of 3 numbers",
    "model_type": "expected a table",
    "model_attributes_type": "expected a table",
    "dict_type": "expected a table",
}


def _format_error(err: dict, root: type[BaseModel]) -> str:
    loc = tuple(err["loc"])
    path = _key_path(loc)
    etype = err["type"]
    raw = err.get("input")
    got = _Clipped(raw)
    if etype == "extra_forbidden":
        return f"{path}: unknown key{_suggest(loc, root)}"
    if etype == "missing":
        if loc and isinstance(loc[-1], int):
            return f"{_key_path(loc[:-1])}: expected a list of 3 numbers"
        return f"{path}: required key is missing"
    if etype == "union_tag_invalid":
        tag = raw.get("type") if isinstance(raw, dict) else raw
        return f"{path}.type: expected one of {', '.join(_LIGHT_TAGS)}, got {_Clipped(tag)!r}"
    if etype == "union_tag_not_found":
        return f"{path}.type: required key is missing (one of {', '.join(_LIGHT_TAGS)})"
    if etype == "finite_number":
        return f"{path}: expected a finite number, got {got!r}"
    if any(_is_type_part(p) for p in loc):
        return f"{path}: expected a number or a list of 3 numbers, got {got!r}"
    msg = err["msg"]
    if etype.startswith("value_error") or etype == "assertion_error":
        msg = clip(msg.removeprefix("Value error, "), 4 * CLIP)
        if msg.startswith(("objects[", "lights[")):
            return msg  # a cross-reference error that carries its own key path
        return f"{path}: {msg}" if path else msg
    if etype in _EXPECTED:
        return f"{path}: {_EXPECTED[etype]}, got {got!r}"
    if etype in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        bound = next(iter(err.get("ctx", {}).values()), None)
        if isinstance(bound, float) and bound.is_integer():
            bound = int(bound)  # "< 90", not "< 90.0"
        op = {
            "greater_than": ">",
            "greater_than_equal": ">=",
            "less_than": "<",
            "less_than_equal": "<=",
        }[etype]
        return f"{path}: expected a value {op} {bound}, got {got!r}"
    if etype == "literal_error":
        return f"{path}: expected {err.get('ctx', {}).get('expected', msg)}, got {got!r}"
    return f"{path}: {msg[0].lower() + msg[1:]}, got {got!r}"


def format_validation_error(exc: ValidationError, source: str, root: type[BaseModel]) -> str:
    """One line for a pydantic error: the source, the key path, what was expected.
    ``root``: the model validated (key suggestions are looked up from it)."""
    errors = exc.errors()
    # a union (float | Vec3) produces one error per branch: report the first
    first = _format_error(errors[0], root)
    more = len({tuple(e["loc"][:2]) for e in errors}) - 1
    tail = f" (and {more} more error{'s' if more > 1 else ''})" if more > 0 else ""
    return f"{source}: {first}{tail}"
