"""Scene files (TOML) -> :class:`gloam.scene.Scene`, with one-line errors that
name the file, the key path and what was expected."""

from __future__ import annotations

import difflib
import sys
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from .errors import SceneError
from .scene import PRIMITIVES, SCENE_WRITER, Scene
from .validation import CLIP, clip, format_validation_error

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def scene_from_dict(data: dict, source: str = "<scene>", base_dir: Path | None = None,
                    overrides: dict | None = None) -> Scene:  # fmt: skip
    """Validate a plain dict (as read from TOML) into a Scene; raises SceneError.

    ``overrides``: {dotted key: value} set in the data first, the keys of a
    batch job's overrides (``lights[1].shadow.filter``, ``objects.NAME.position``,
    ``camera.orbit``; see :mod:`gloam.overrides`)."""
    if overrides:
        from .overrides import apply_overrides

        data = apply_overrides(data, overrides, f"{source}: --set", SceneError)
    try:
        scene = Scene.model_validate(data)
    except ValidationError as exc:
        raise SceneError(format_validation_error(exc, source, Scene)) from None
    except RecursionError:
        raise SceneError(f"{source}: the scene is nested too deeply") from None
    scene.source = source
    scene.base_dir = base_dir if base_dir is not None else Path.cwd()
    check_files(scene)
    return scene


def file_kind(path: Path) -> str:
    """ "file" (a regular file), "folder", "missing", "other" (a FIFO, a device:
    never opened, it could block forever), or why the path cannot be used
    (a name too long, a loop of links, no permission)."""
    import stat

    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return "missing"
    except NotADirectoryError:
        return "missing"
    except OSError as exc:
        return f"cannot use the path ({exc.strerror or type(exc).__name__})"
    except ValueError:  # an embedded NUL byte
        return "cannot use the path (it contains a NUL character)"
    if stat.S_ISREG(mode):
        return "file"
    if stat.S_ISDIR(mode):
        return "folder"
    return "other"


def check_file(path: Path, where: str, what: str = "file") -> None:
    """Raise SceneError at ``where`` unless ``path`` is a regular file."""
    kind = file_kind(path)
    if kind == "file":
        return
    shown = clip(str(path), 4 * CLIP)
    if kind == "missing":
        raise SceneError(f"{where}: file not found: {shown}")
    if kind == "folder":
        raise SceneError(f"{where}: {shown} is a folder, not {what}")
    if kind == "other":
        raise SceneError(f"{where}: {shown} is not a regular file (a pipe or a device?)")
    raise SceneError(f"{where}: {shown}: {kind}")


def check_files(scene: Scene) -> None:
    """Every file the scene names must exist (mesh files, textures)."""
    for i, obj in enumerate(scene.objects):
        if isinstance(obj.mesh, str) and obj.mesh not in PRIMITIVES:
            p = scene.resolve(obj.mesh)
            kind = file_kind(p)
            if kind != "missing":
                check_file(p, f"{scene.source}: objects[{i}].mesh", "a mesh file")
            else:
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
            check_file(scene.resolve(f), where, "an image file")


def read_toml(path: str | Path, what: str = "scene file", error=SceneError) -> dict:
    """The data of a TOML file; ``error`` (a GloamError class) with a one-line
    message naming the file and ``what`` it is for anything unreadable: missing,
    not a regular file (a FIFO is never opened), not UTF-8, invalid or too deeply
    nested TOML."""
    path = Path(path)
    kind = file_kind(path)
    if kind not in ("file", "missing"):
        raise error(f"{clip(str(path), 4 * CLIP)}: not a {what} ({kind})")
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise error(f"{path}: {what} not found") from None
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror}") from None
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise error(f"{path}: not a text (UTF-8) TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: invalid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{path}: invalid TOML: nested too deeply") from None


def load_scene(path: str | Path, overrides: dict | None = None) -> Scene:
    """Read and validate a TOML scene file. Raises :class:`SceneError`.
    ``overrides``: as :func:`scene_from_dict`'s, set before validation."""
    path = Path(path)
    return scene_from_dict(read_toml(path), source=str(path), base_dir=path.resolve().parent,
                           overrides=overrides)  # fmt: skip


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


SCENE_WRITER[0] = scene_to_toml
