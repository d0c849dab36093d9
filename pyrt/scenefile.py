"""Scene files: TOML in, a documented object model, TOML out (round-trips).

The format is POV-Ray's scene in TOML (README, "Scene file"): ``[camera]``, ``[render]``,
``[[light]]`` and ``[[object]]`` tables, with POV-Ray 3.7's defaults where it has one. Every
problem is reported as one :class:`SceneFileError` naming the file, the table (object index and
name) and the field, e.g. ``scene.toml: object 2 ('ball'): radius: must be > 0, got -1.0``.
"""

from __future__ import annotations

import json
import math
import numbers
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

# tomli, not the standard library's tomllib: scene files use TOML 1.1's multi-line inline
# tables (finish = { ... } over several lines), which tomllib (TOML 1.0) rejects
import tomli as tomllib

from .math.povray import povray_transform

# ---------------------------------------------------------------------------------------------
# the object model


@dataclass
class Camera:
    """POV-Ray's camera (povray-semantics §2). ``None`` means "not written": POV-Ray then uses
    its default (direction z, up y, right x·width/height, sky y) and skips the step that the
    keyword triggers (``angle`` rescales direction, ``look_at`` re-aims the frame)."""

    type: str = "perspective"            # or "orthographic", "spherical"
    location: tuple = (0.0, 0.0, 0.0)
    look_at: tuple | None = None
    # perspective, orthographic: the horizontal field of view, degrees, 0 < angle < 180;
    # spherical: h or (h, v), the horizontal and vertical spans in degrees (0 < h <= 360,
    # 0 < v <= 180; v defaults to h/2, and both to 360 and 180 when angle is not written)
    angle: float | tuple | None = None
    sky: tuple = (0.0, 1.0, 0.0)
    up: tuple | None = None
    right: tuple | None = None
    direction: tuple | None = None


@dataclass
class RenderSettings:
    """``[render]``: image size (pixels) and global settings, overridden by the command line."""

    width: int = 640
    height: int = 480
    background: tuple = (0.0, 0.0, 0.0)
    ambient_light: tuple = (1.0, 1.0, 1.0)
    max_trace_level: int = 5
    adc_bailout: float = 1.0 / 255.0


@dataclass
class Light:
    """A point light with hard shadows. ``fade_distance``/``fade_power`` as in POV-Ray
    (no distance falloff unless both are set); ``shadowless`` lights cast no shadows and give
    no highlights."""

    location: tuple = (0.0, 0.0, 0.0)
    color: tuple = (1.0, 1.0, 1.0)
    fade_distance: float = 0.0
    fade_power: float = 0.0
    shadowless: bool = False


@dataclass
class Finish:
    """POV-Ray 3.7's classic finish and its defaults. ``ambient``, ``emission`` and
    ``reflection`` may be a number or an rgb triple (a number s means (s, s, s))."""

    ambient: float | tuple = 0.1
    diffuse: float = 0.6
    brilliance: float = 1.0
    phong: float = 0.0
    phong_size: float = 40.0
    specular: float = 0.0
    roughness: float = 0.05
    reflection: float | tuple = 0.0
    emission: float | tuple = 0.0


@dataclass
class SceneObject:
    """One ``[[object]]``: ``type`` and the parameters of ``Scene.add_<type>``, the pigment
    ``color`` (POV-Ray's default pigment is black), a finish, and ``transform``, a list of
    one-key steps (scale, rotate, translate, matrix) applied in written order."""

    type: str
    params: dict = field(default_factory=dict)
    name: str | None = None
    color: tuple = (0.0, 0.0, 0.0)
    finish: Finish = field(default_factory=Finish)
    transform: list = field(default_factory=list)
    no_shadow: bool = False

    def matrix(self) -> np.ndarray | None:
        """The object-to-world 4x4 of ``transform`` (None when empty)."""
        return povray_transform(self.transform) if self.transform else None


@dataclass
class SceneDescription:
    """A whole scene file. :meth:`build` makes the :class:`pyrt.Scene` to intersect (object i
    is geometry id i); :func:`save_scene` writes it back as TOML."""

    camera: Camera = field(default_factory=Camera)
    render: RenderSettings = field(default_factory=RenderSettings)
    lights: list = field(default_factory=list)
    objects: list = field(default_factory=list)
    path: str | None = None

    def build(self, shadow_casters_only: bool = False):
        """The geometry as a :class:`pyrt.Scene`; with ``shadow_casters_only`` the objects
        marked ``no_shadow`` are left out (ids then differ: only for shadow rays)."""
        from .scene import Scene

        scene = Scene()
        for k, obj in enumerate(self.objects):
            if shadow_casters_only and obj.no_shadow:
                continue
            try:
                _add(scene, obj, self.path)
            except (TypeError, ValueError, ImportError) as exc:
                raise SceneFileError(_where(self.path, "object", k, obj.name), str(exc)) from None
        return scene


class SceneFileError(ValueError):
    """A scene file that cannot be used; the message names file, table and field."""

    def __init__(self, where: str, message: str) -> None:
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)


# ---------------------------------------------------------------------------------------------
# schema: the parameters of each add_* method and what each value must be

VEC3, NUM, BOOL, STR, INT, VEC3_LIST, INT3_LIST = (
    "a list of 3 numbers", "a number", "true or false", "a string", "an integer",
    "a list of [x, y, z] points", "a list of [i, j, k] integer triples")
ANGLE = "a number, or [h, v] for a spherical camera"

# type -> {parameter: (kind, required)}; tests check these against the add_* signatures
OBJECT_PARAMS: dict[str, dict[str, tuple[str, bool]]] = {
    "sphere": {"center": (VEC3, True), "radius": (NUM, True)},
    "plane": {"normal": (VEC3, True), "distance": (NUM, True)},
    "box": {"corner1": (VEC3, True), "corner2": (VEC3, True)},
    "cylinder": {"base": (VEC3, True), "cap": (VEC3, True), "radius": (NUM, True),
                 "open": (BOOL, False)},
    "cone": {"base": (VEC3, True), "base_radius": (NUM, True), "cap": (VEC3, True),
             "cap_radius": (NUM, True), "open": (BOOL, False)},
    "disc": {"center": (VEC3, True), "normal": (VEC3, True), "radius": (NUM, True),
             "hole_radius": (NUM, False)},
    "torus": {"major_radius": (NUM, True), "minor_radius": (NUM, True)},
    "triangle": {"a": (VEC3, True), "b": (VEC3, True), "c": (VEC3, True)},
    "mesh": {"vertices": (VEC3_LIST, True), "faces": (INT3_LIST, False)},
    "instance": {"geometry_id": (INT, True)},
    "infinite_cylinder": {"point": (VEC3, True), "axis": (VEC3, True), "radius": (NUM, True)},
    "infinite_cone": {"apex": (VEC3, True), "axis": (VEC3, True), "half_angle_deg": (NUM, True)},
}
OBJECT_KEYS = ("type", "name", "color", "finish", "transform", "no_shadow")

CAMERA_FIELDS = {"type": STR, "location": VEC3, "look_at": VEC3, "angle": ANGLE, "sky": VEC3,
                 "up": VEC3, "right": VEC3, "direction": VEC3}
RENDER_FIELDS = {"width": INT, "height": INT, "background": VEC3, "ambient_light": VEC3,
                 "max_trace_level": INT, "adc_bailout": NUM}
LIGHT_FIELDS = {"location": VEC3, "color": VEC3, "fade_distance": NUM, "fade_power": NUM,
                "shadowless": BOOL}
FINISH_FIELDS = {"ambient": "rgb", "diffuse": NUM, "brilliance": NUM, "phong": NUM,
                 "phong_size": NUM, "specular": NUM, "roughness": NUM, "reflection": "rgb",
                 "emission": "rgb"}
TOP_LEVEL = ("camera", "render", "light", "object")


class _Bad(Exception):
    """A problem in one field, re-raised with the table's location as SceneFileError."""

    def __init__(self, field_name: str, message: str) -> None:
        super().__init__(f"{field_name}: {message}" if field_name else message)


def _kind_of(value) -> str:
    return {bool: "a boolean", str: "a string", int: "an integer", float: "a number",
            list: "a list", dict: "a table"}.get(type(value), type(value).__name__)


def _number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _Bad(name, f"expected a number, got {_kind_of(value)} ({value!r})")
    if not math.isfinite(value):
        raise _Bad(name, f"must be finite, got {value!r}")
    return float(value)


def _value(name: str, kind: str, value):
    if kind == NUM:
        return _number(name, value)
    if kind == ANGLE:
        if isinstance(value, list):
            if len(value) not in (1, 2):
                raise _Bad(name, f"expected {ANGLE}, got a list of {len(value)}")
            return tuple(_number(f"{name}[{i}]", v) for i, v in enumerate(value))
        return _number(name, value)
    if kind == INT:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _Bad(name, f"expected an integer, got {_kind_of(value)} ({value!r})")
        return value
    if kind == BOOL:
        if not isinstance(value, bool):
            raise _Bad(name, f"expected true or false, got {_kind_of(value)} ({value!r})")
        return value
    if kind == STR:
        if not isinstance(value, str):
            raise _Bad(name, f"expected a string, got {_kind_of(value)} ({value!r})")
        return value
    if kind == VEC3:
        if not isinstance(value, list) or len(value) != 3:
            raise _Bad(name, f"expected {VEC3}, got {value!r}")
        return tuple(_number(f"{name}[{i}]", v) for i, v in enumerate(value))
    if kind == "rgb":
        if isinstance(value, list):
            return _value(name, VEC3, value)
        return _number(name, value)
    if kind in (VEC3_LIST, INT3_LIST):
        if not isinstance(value, list) or not all(isinstance(r, list) and len(r) == 3
                                                  for r in value):
            raise _Bad(name, f"expected {kind}")
        if kind == INT3_LIST:
            for i, row in enumerate(value):
                for j, v in enumerate(row):
                    if isinstance(v, bool) or not isinstance(v, int):
                        raise _Bad(f"{name}[{i}][{j}]", f"expected an integer, got {v!r}")
            return np.array(value, dtype=np.int64).reshape(-1, 3)
        rows = [[_number(f"{name}[{i}][{j}]", v) for j, v in enumerate(r)]
                for i, r in enumerate(value)]
        return np.array(rows, dtype=np.float64).reshape(-1, 3)
    raise AssertionError(kind)


def _table(name: str, value) -> dict:
    if not isinstance(value, dict):
        raise _Bad(name, f"expected a table, got {_kind_of(value)}")
    return value


def _fields(table: dict, allowed: Mapping[str, str], context: str) -> dict:
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise _Bad(unknown[0], f"unknown key in {context}; expected one of "
                               f"{', '.join(allowed)}")
    return {k: _value(k, allowed[k], v) for k, v in table.items()}


def _where(path, table: str, index: int | None = None, name: str | None = None) -> str:
    parts = [os.fspath(path)] if path else []
    if index is not None:
        parts.append(f"{table} {index}" + (f" ({name!r})" if name else ""))
    elif table:
        parts.append(f"[{table}]")
    return ": ".join(parts)


# ---------------------------------------------------------------------------------------------
# parsing


def load_scene(path: str | os.PathLike) -> SceneDescription:
    """Read and validate a TOML scene file (README, "Scene file").

    Raises :class:`SceneFileError` (a ValueError) naming the file, the table and the field for
    a missing file, TOML syntax, an unknown key or object type, a wrong value type, a missing
    field or an invalid value (the same checks as the ``add_*`` methods)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneFileError(str(p), "no such file") from None
    except IsADirectoryError:
        raise SceneFileError(str(p), "is a directory, not a scene file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneFileError(str(p), f"cannot read it ({exc})") from None
    return parse_scene(text, path=str(p))


def parse_scene(text: str, path: str | None = None) -> SceneDescription:
    """:func:`load_scene` for TOML text already in memory (``path`` only labels errors)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneFileError(path or "<scene>", f"TOML syntax error: {exc}") from None
    return from_dict(data, path=path)


def from_dict(data: Mapping, path: str | None = None) -> SceneDescription:
    """A SceneDescription from the parsed TOML tables (the same checks as load_scene)."""
    unknown = sorted(set(data) - set(TOP_LEVEL))
    if unknown:
        raise SceneFileError(path or "", f"unknown table {unknown[0]!r}; expected "
                                         f"{', '.join(TOP_LEVEL)} ([[light]], [[object]])")
    desc = SceneDescription(path=path)
    try:
        cam = _fields(_table("camera", data.get("camera", {})), CAMERA_FIELDS, "[camera]")
        desc.camera = replace(Camera(), **cam)
        _check_camera(desc.camera)
    except _Bad as exc:
        raise SceneFileError(_where(path, "camera"), str(exc)) from None
    try:
        settings = _fields(_table("render", data.get("render", {})), RENDER_FIELDS, "[render]")
        desc.render = replace(RenderSettings(), **settings)
        _check_render(desc.render)
    except _Bad as exc:
        raise SceneFileError(_where(path, "render"), str(exc)) from None
    for key, parse, out in (("light", _light, desc.lights), ("object", _object, desc.objects)):
        entries = data.get(key, [])
        if not isinstance(entries, list):
            raise SceneFileError(_where(path, key), f"write [[{key}]] (an array of tables)")
        for k, entry in enumerate(entries):
            name = entry.get("name") if isinstance(entry, dict) else None
            try:
                out.append(parse(_table("", entry)))
            except _Bad as exc:
                raise SceneFileError(_where(path, key, k, name if isinstance(name, str)
                                            else None), str(exc)) from None
    desc.build()  # every add_* check, reported per object
    return desc


CAMERA_TYPES = ("perspective", "orthographic", "spherical")


def _check_camera(cam: Camera) -> None:
    if cam.type not in CAMERA_TYPES:
        raise _Bad("type", f"expected one of {', '.join(map(repr, CAMERA_TYPES))}, "
                           f"got {cam.type!r}")
    if cam.type == "spherical":
        try:
            spherical_angles(cam)
        except ValueError as exc:
            raise _Bad("angle", str(exc)) from None
    elif cam.angle is not None:
        if isinstance(cam.angle, (tuple, list)):
            raise _Bad("angle", f"a {cam.type} camera takes one number (the horizontal field "
                                f"of view), got {list(cam.angle)}")
        if (isinstance(cam.angle, bool) or not isinstance(cam.angle, numbers.Real)
                or not 0 < cam.angle < 180):
            raise _Bad("angle", f"must be between 0 and 180 degrees (exclusive), "
                                f"got {cam.angle}")
    for name in ("sky", "up", "right", "direction"):
        v = getattr(cam, name)
        if v is not None and not any(v):
            raise _Bad(name, "must not be the zero vector")
    if cam.look_at is not None and tuple(cam.look_at) == tuple(cam.location):
        raise _Bad("look_at", "must differ from location (POV-Ray: fatal error)")


def check_camera(cam: Camera) -> None:
    """ValueError naming the field (``camera.angle: ...``) for a camera that POV-Ray would
    refuse or that pyrt cannot trace: what a scene file's [camera] is checked for, applied
    to cameras built in code too."""
    try:
        _check_camera(cam)
    except _Bad as exc:
        raise ValueError(f"camera.{exc}") from None


def spherical_angles(cam: Camera) -> tuple[float, float]:
    """A spherical camera's (horizontal, vertical) spans in degrees, POV-Ray's
    ``spherical angle h [, v]``: v defaults to h/2, and (h, v) to (360, 180). ValueError
    outside 0 < h <= 360, 0 < v <= 180 (wider spans would trace the same directions twice)."""
    a = cam.angle
    if a is None:
        return 360.0, 180.0
    parts = list(a) if isinstance(a, (tuple, list)) else [a]
    if len(parts) not in (1, 2) or not all(isinstance(x, numbers.Real) and
                                           not isinstance(x, bool) for x in parts):
        raise ValueError(f"a spherical camera's angle is h or (h, v) in degrees, got {a!r}")
    h = float(parts[0])
    v = h / 2 if len(parts) == 1 else float(parts[1])
    if not (math.isfinite(h) and 0 < h <= 360):
        raise ValueError(f"a spherical camera's horizontal span must be in (0, 360] degrees, "
                         f"got {h}")
    if not (math.isfinite(v) and 0 < v <= 180):
        raise ValueError(f"a spherical camera's vertical span must be in (0, 180] degrees, "
                         f"got {v}")
    return h, v


def _check_render(r: RenderSettings) -> None:
    for name in ("width", "height"):
        v = getattr(r, name)
        if not 1 <= v <= 65536:
            raise _Bad(name, f"must be between 1 and 65536 pixels, got {v}")
    if r.max_trace_level < 1:
        raise _Bad("max_trace_level", f"must be >= 1, got {r.max_trace_level}")
    if r.adc_bailout < 0:
        raise _Bad("adc_bailout", f"must be >= 0, got {r.adc_bailout}")


def _light(table: dict) -> Light:
    values = _fields(table, LIGHT_FIELDS, "[[light]]")
    if "location" not in values:
        raise _Bad("location", "missing (every light needs a location)")
    return replace(Light(), **values)


def _object(table: dict) -> SceneObject:
    if "type" not in table:
        raise _Bad("type", f"missing; expected one of {', '.join(OBJECT_PARAMS)}")
    kind = _value("type", STR, table["type"])
    if kind not in OBJECT_PARAMS:
        raise _Bad("type", f"unknown object type {kind!r}; expected one of "
                           f"{', '.join(OBJECT_PARAMS)}")
    schema = OBJECT_PARAMS[kind]
    if kind == "mesh" and "file" in table:
        return _mesh_file_object(table)
    unknown = sorted(set(table) - set(schema) - set(OBJECT_KEYS))
    if unknown:
        raise _Bad(unknown[0], f"unknown key for a {kind}; expected "
                               f"{', '.join([*schema, *OBJECT_KEYS[1:]])}")
    obj = SceneObject(type=kind)
    for pname, (pkind, required) in schema.items():
        if pname in table:
            obj.params[pname] = _value(pname, pkind, table[pname])
        elif required or kind == "mesh":
            hint = " (or file = \"…\")" if kind == "mesh" else ""
            raise _Bad(pname, f"missing (a {kind} needs {', '.join(schema)}{hint})")
    _object_common(obj, table)
    return obj


def _mesh_file_object(table: dict) -> SceneObject:
    """``type = "mesh", file = "…"`` (relative paths are resolved against the scene file's
    folder when the scene is built)."""
    extra = sorted(set(table) - {"file"} - set(OBJECT_KEYS))
    if extra:
        raise _Bad(extra[0], "a mesh from a file takes no inline vertices or faces" if extra[0]
                   in ("vertices", "faces") else "unknown key for a mesh file; expected file, "
                   + ", ".join(OBJECT_KEYS[1:]))
    obj = SceneObject(type="mesh", params={"file": _value("file", STR, table["file"])})
    _object_common(obj, table)
    return obj


def _object_common(obj: SceneObject, table: dict) -> None:
    if "name" in table:
        obj.name = _value("name", STR, table["name"])
    if "color" in table:
        obj.color = _value("color", VEC3, table["color"])
    if "no_shadow" in table:
        obj.no_shadow = _value("no_shadow", BOOL, table["no_shadow"])
    if "finish" in table:
        fin = _fields(_table("finish", table["finish"]), FINISH_FIELDS, "finish")
        obj.finish = replace(Finish(), **fin)
        _check_finish(obj.finish)
    if "transform" in table:
        obj.transform = _transform(table["transform"])


def _check_finish(f: Finish) -> None:
    if f.roughness <= 0:
        raise _Bad("finish.roughness", f"must be > 0, got {f.roughness}")
    if f.phong_size < 0:
        raise _Bad("finish.phong_size", f"must be >= 0, got {f.phong_size}")


_STEP_KINDS = {"scale": "scale", "rotate": VEC3, "translate": VEC3, "matrix": "matrix"}


def _transform(value) -> list:
    if not isinstance(value, list):
        raise _Bad("transform", "expected a list of steps such as [{ rotate = [0, 45, 0] }]")
    steps = []
    for k, step in enumerate(value):
        where = f"transform[{k}]"
        if not isinstance(step, dict) or len(step) != 1:
            raise _Bad(where, "expected a table with one key: scale, rotate, translate or "
                              "matrix")
        (op, v), = step.items()
        if op not in _STEP_KINDS:
            raise _Bad(where, f"unknown step {op!r}; expected scale, rotate, translate or "
                              "matrix")
        if op == "scale" and not isinstance(v, list):
            v = _number(f"{where}.scale", v)
        elif op == "matrix":
            if not isinstance(v, list) or len(v) != 12:
                raise _Bad(f"{where}.matrix", "expected POV-Ray's 12 numbers")
            v = [_number(f"{where}.matrix[{i}]", x) for i, x in enumerate(v)]
        else:
            v = list(_value(f"{where}.{op}", VEC3, v))
        try:
            povray_transform([{op: v}])
        except (TypeError, ValueError) as exc:
            raise _Bad(f"{where}.{op}", str(exc).split(": ", 1)[-1]) from None
        steps.append({op: v})
    return steps


def mesh_file_path(obj: SceneObject, scene_path: str | None) -> Path:
    """Where a ``file = "…"`` mesh lives: relative to the scene file's folder."""
    p = Path(obj.params["file"])
    if not p.is_absolute() and scene_path:
        p = Path(scene_path).parent / p
    return p


def _add(scene, obj: SceneObject, scene_path: str | None = None) -> int:
    transform = obj.matrix()
    if obj.type == "mesh" and "file" in obj.params:
        return scene.add_mesh_file(mesh_file_path(obj, scene_path), transform=transform,
                                   name=obj.name)
    return getattr(scene, f"add_{obj.type}")(**obj.params, transform=transform, name=obj.name)


# ---------------------------------------------------------------------------------------------
# writing


def save_scene(desc: SceneDescription, path: str | os.PathLike) -> None:
    """Write ``desc`` as TOML that :func:`load_scene` reads back to an equal description.
    The file is replaced atomically (a temporary file in the same folder, then a rename)."""
    from .imageio import atomic_path

    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(dumps_scene(desc))


def dumps_scene(desc: SceneDescription) -> str:
    """The TOML text of ``desc``; fields equal to their default are left out."""
    out = []
    for title, obj, kinds in (("camera", desc.camera, CAMERA_FIELDS),
                              ("render", desc.render, RENDER_FIELDS)):
        lines = _changed_fields(obj, kinds)
        if lines:
            out += [f"[{title}]", *lines, ""]
    for light in desc.lights:
        out += ["[[light]]", *_changed_fields(light, LIGHT_FIELDS, keep=("location",)), ""]
    for obj in desc.objects:
        out += ["[[object]]", f"type = {_toml(obj.type)}"]
        if obj.name is not None:
            out.append(f"name = {_toml(obj.name)}")
        for pname in (*OBJECT_PARAMS[obj.type], "file"):
            if pname in obj.params:
                out.append(f"{pname} = {_toml(obj.params[pname])}")
        if obj.color != SceneObject.__dataclass_fields__["color"].default:
            out.append(f"color = {_toml(obj.color)}")
        fin = {f.name: getattr(obj.finish, f.name) for f in fields(Finish)
               if getattr(obj.finish, f.name) != f.default}
        if fin:
            out.append("finish = { " + ", ".join(f"{k} = {_toml(v)}" for k, v in fin.items())
                       + " }")
        if obj.transform:
            steps = ", ".join("{ " + f"{op} = {_toml(v)}" + " }"
                              for step in obj.transform for op, v in step.items())
            out.append(f"transform = [{steps}]")
        if obj.no_shadow:
            out.append("no_shadow = true")
        out.append("")
    return "\n".join(out)


def _changed_fields(obj, kinds: Mapping[str, str], keep: tuple = ()) -> list[str]:
    lines = []
    for f in fields(obj):
        if f.name not in kinds:
            continue
        v = getattr(obj, f.name)
        if v is None or (v == f.default and f.name not in keep):
            continue
        lines.append(f"{f.name} = {_toml(v)}")
    return lines


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # shortest text that reads back to the same float64
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # JSON's escapes are valid TOML basic strings
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")
