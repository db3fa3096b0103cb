"""Scene files (TOML) -> :class:`gloam.scene.Scene`, with one-line errors that
name the file, the key path and what was expected."""

from __future__ import annotations

import difflib
import sys
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from .errors import SceneError
from .scene import PRIMITIVES, Scene

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_LIGHT_TAGS = ("ambient", "directional", "point", "spot")


_TYPE_NAMES = ("float", "int", "str", "bool")
_TYPE_PREFIXES = ("tuple[", "list[", "function-")


def _is_type_part(part: Any) -> bool:
    """pydantic names union members in ``loc`` ('float', 'tuple[float, ...]')."""
    return isinstance(part, str) and (part in _TYPE_NAMES or part.startswith(_TYPE_PREFIXES))


def _key_path(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif (part in _LIGHT_TAGS and out.startswith("lights[")) or _is_type_part(part):
            continue  # pydantic's union member names, not keys of the file
        else:
            out += ("." if out else "") + str(part)
    return out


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


def _fields_at(loc: tuple) -> list[str]:
    """The key names valid at ``loc`` (the path of a table in the file)."""
    models: list[type[BaseModel]] = [Scene]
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


def _suggest(loc: tuple) -> str:
    close = difflib.get_close_matches(str(loc[-1]), _fields_at(loc[:-1]), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


_EXPECTED = {
    "float_parsing": "expected a number",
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


def _format_error(err: dict) -> str:
    loc = tuple(err["loc"])
    path = _key_path(loc)
    etype = err["type"]
    got = err.get("input")
    if etype == "extra_forbidden":
        return f"{path}: unknown key{_suggest(loc)}"
    if etype == "missing":
        if loc and isinstance(loc[-1], int):
            return f"{_key_path(loc[:-1])}: expected a list of 3 numbers"
        return f"{path}: required key is missing"
    if etype == "union_tag_invalid":
        tag = got.get("type") if isinstance(got, dict) else got
        return f"{path}.type: expected one of {', '.join(_LIGHT_TAGS)}, got {tag!r}"
    if etype == "union_tag_not_found":
        return f"{path}.type: required key is missing (one of {', '.join(_LIGHT_TAGS)})"
    if any(_is_type_part(p) for p in loc):
        return f"{path}: expected a number or a list of 3 numbers, got {got!r}"
    msg = err["msg"]
    if etype.startswith("value_error") or etype == "assertion_error":
        msg = msg.removeprefix("Value error, ")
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


def format_validation_error(exc: ValidationError, source: str) -> str:
    """One line for a pydantic error: the source, the key path, what was expected."""
    errors = exc.errors()
    # a union (float | Vec3) produces one error per branch: report the first
    first = _format_error(errors[0])
    more = len({tuple(e["loc"][:2]) for e in errors}) - 1
    tail = f" (and {more} more error{'s' if more > 1 else ''})" if more > 0 else ""
    return f"{source}: {first}{tail}"


def scene_from_dict(data: dict, source: str = "<scene>", base_dir: Path | None = None) -> Scene:
    """Validate a plain dict (as read from TOML) into a Scene; raises SceneError."""
    try:
        scene = Scene.model_validate(data)
    except ValidationError as exc:
        raise SceneError(format_validation_error(exc, source)) from None
    scene.source = source
    scene.base_dir = base_dir if base_dir is not None else Path.cwd()
    check_files(scene)
    return scene


def check_files(scene: Scene) -> None:
    """Every file the scene names must exist (mesh files, textures)."""
    for i, obj in enumerate(scene.objects):
        if isinstance(obj.mesh, str) and obj.mesh not in PRIMITIVES:
            p = scene.resolve(obj.mesh)
            if p.is_dir():
                raise SceneError(
                    f"{scene.source}: objects[{i}].mesh: {p} is a folder, not a mesh file"
                )
            if not p.is_file():
                close = difflib.get_close_matches(obj.mesh, list(PRIMITIVES), n=1, cutoff=0.6)
                hint = (
                    f" (did you mean the primitive '{close[0]}'?)"
                    if close
                    else f" (expected a primitive: {', '.join(PRIMITIVES)}, or a mesh file)"
                )
                raise SceneError(f"{scene.source}: objects[{i}].mesh: file not found: {p}{hint}")
        for key in ("texture", "normal_map", "height_map"):
            f = getattr(obj.material, key)
            if f is None:
                continue
            where = f"{scene.source}: objects[{i}].material.{key}"
            if scene.resolve(f).is_dir():
                raise SceneError(f"{where}: {scene.resolve(f)} is a folder, not an image file")
            if not scene.resolve(f).is_file():
                raise SceneError(f"{where}: file not found: {scene.resolve(f)}")


def load_scene(path: str | Path) -> Scene:
    """Read and validate a TOML scene file. Raises :class:`SceneError`."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SceneError(f"{path}: scene file not found") from None
    except OSError as exc:
        raise SceneError(f"{path}: cannot read scene file: {exc.strerror}") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not a text (UTF-8) TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: invalid TOML: {exc}") from None
    return scene_from_dict(data, source=str(path), base_dir=path.resolve().parent)


# --- writing ------------------------------------------------------------------------

#: keys that name files, resolved against the scene's folder
_FILE_KEYS = ("texture", "normal_map", "height_map")


def _plain(value):
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def _same(a, b) -> bool:
    """Equal as scene values: 1 and 1.0 are the same number, True is not 1."""
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return a == b
    return type(a) is type(b) and a == b


def _dump(model: BaseModel, where: str) -> dict:
    """A model as TOML-ready data: only the keys whose value is not the default,
    plus a light's ``type`` (the tag that picks its kind)."""
    out: dict[str, Any] = {}
    for name, info in type(model).model_fields.items():
        if info.exclude:
            continue
        value = getattr(model, name)
        key = f"{where}.{name}" if where else name
        if isinstance(value, BaseModel):
            sub = _dump(value, key)
            if sub or info.get_default(call_default_factory=False) is None:
                out[name] = sub
            continue
        if isinstance(value, list) and value and isinstance(value[0], BaseModel):
            out[name] = [_dump(v, f"{key}[{i}]") for i, v in enumerate(value)]
            continue
        if isinstance(value, dict) and any(isinstance(v, list) for v in value.values()):
            out[name] = {
                k: [_dump(x, f"{key}.{k}[{i}]") for i, x in enumerate(v)] for k, v in value.items()
            }
            continue
        if name == "type" and where.startswith("lights["):
            out[name] = value
            continue
        default = info.get_default(call_default_factory=True)
        if _same(value, default):
            continue
        if value is None:
            raise SceneError(f"{key}: None cannot be written to TOML (the default is {default!r})")
        if name == "mesh" and not isinstance(value, str):
            raise SceneError(
                f"{key}: a {type(value).__name__} made in Python cannot be written to a "
                "scene file; export it first (mesh.export('model.glb')) and name the file"
            )
        out[name] = _plain(value)
    if "type" in out and where.startswith("lights["):
        out = {"type": out.pop("type"), **out}  # a light's kind first, as people write it
    return out


def scene_to_dict(scene: Scene, folder: Path | None = None) -> dict:
    """The scene as the plain data of a scene file: defaults omitted, file paths
    made relative to ``folder`` (the folder the file will be in), or kept as
    written when ``folder`` is None."""
    data = _dump(scene, "")
    if folder is None:
        return data
    import os

    def rel(path: str) -> str:
        target = scene.resolve(path).resolve()
        try:
            return Path(os.path.relpath(target, Path(folder).resolve())).as_posix()
        except ValueError:  # another drive (Windows): absolute
            return target.as_posix()

    for obj in data.get("objects", []):
        if "mesh" in obj and obj["mesh"] not in PRIMITIVES:
            obj["mesh"] = rel(obj["mesh"])
        for key in _FILE_KEYS:
            if key in obj.get("material", {}):
                obj["material"][key] = rel(obj["material"][key])
    env = data.get("environment")
    if env is not None:
        m = env["map"]
        env["map"] = {k: rel(v) for k, v in m.items()} if isinstance(m, dict) else rel(m)
    return data


def scene_to_toml(scene: Scene, folder: Path | None = None) -> str:
    """The scene as scene-file text (TOML) that loads back to an equal scene."""
    import re

    import tomli_w

    text = tomli_w.dumps(scene_to_dict(scene, folder))

    # tomli-w writes every array one item a line: put short ones of plain items
    # (numbers, strings without brackets) on one line, as people write them
    def one_line(m: re.Match) -> str:
        items = [line.strip()[:-1] for line in m.group(1).splitlines()]
        joined = "[" + ", ".join(items) + "]"
        return joined if len(joined) <= 80 else m.group(0)

    return re.sub(r"\[\n((?:[ \t]+[^\n\[\]{}]*,\n)+)[ \t]*\]", one_line, text)


def save_scene(scene: Scene, path: str | Path) -> Path:
    """Write ``scene`` to a TOML scene file (atomically): every key that differs
    from its default, file paths relative to the new file's folder. Loading it
    back gives an equal scene. Returns the path."""
    from .errors import OutputError
    from .images import _atomic_write, check_output_path

    p = check_output_path(path, {".toml": "TOML"})
    text = scene_to_toml(scene, p.parent if str(p.parent) else Path("."))
    try:
        _atomic_write(p, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    except OSError as exc:  # pragma: no cover - _atomic_write reports OS errors itself
        raise OutputError(f"{p}: {exc}") from None
    return p
