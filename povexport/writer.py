"""The .pov text of a scene: header, global settings, camera, background, lights, objects."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from . import passes
from .sdl import ExportError, safe_comment, sdl_number, sdl_vector


def _rgb(value, what: str) -> str:
    v = np.broadcast_to(np.asarray(value, dtype=np.float64), 3)
    return f"rgb {sdl_vector(v, what)}"


def _camera(cam, width: int, height: int) -> list[str]:
    from pyrt.camera import camera_frame

    out = ["camera {", f"  {cam.type}", f"  location {sdl_vector(cam.location, 'location')}"]
    ortho_scaled = (cam.type == "orthographic" and cam.up is None and cam.right is None
                    and cam.angle is None)
    if ortho_scaled:
        # pyrt scales an orthographic camera's default up/right to the look_at distance;
        # POV-Ray would not (it would count the exported right as written): write the frame
        f = camera_frame(cam, width, height)
        out += [f"  direction {sdl_vector(f.direction, 'direction')}",
                f"  up {sdl_vector(f.up, 'up')}", f"  right {sdl_vector(f.right, 'right')}",
                "}"]
        return out
    if cam.direction is not None:
        out.append(f"  direction {sdl_vector(cam.direction, 'direction')}")
    if cam.up is not None:
        out.append(f"  up {sdl_vector(cam.up, 'up')}")
    out.append(f"  right {sdl_vector(cam.right, 'right')}" if cam.right is not None
               else "  right x*image_width/image_height")
    if tuple(cam.sky) != (0.0, 1.0, 0.0):
        out.append(f"  sky {sdl_vector(cam.sky, 'sky')}")
    if cam.type == "spherical":  # both spans written: no reliance on POV-Ray's defaults
        from pyrt.scenefile import spherical_angles

        h, v = spherical_angles(cam)
        out.append(f"  angle {sdl_number(h, 'angle')}, {sdl_number(v, 'angle')}")
    elif cam.angle is not None:
        out.append(f"  angle {sdl_number(cam.angle, 'angle')}")
    if cam.look_at is not None:
        out.append(f"  look_at {sdl_vector(cam.look_at, 'look_at')}")
    out.append("}")
    return out


def _shape(obj, scene_path=None) -> str:
    p = obj.params
    v = sdl_vector
    n = sdl_number
    kind = obj.type
    if kind == "sphere":
        return f"sphere {{ {v(p['center'])}, {n(p['radius'])}"
    if kind == "plane":
        return f"plane {{ {v(p['normal'])}, {n(p['distance'])}"
    if kind == "box":
        return f"box {{ {v(p['corner1'])}, {v(p['corner2'])}"
    if kind == "cylinder":
        tail = " open" if p.get("open") else ""
        return f"cylinder {{ {v(p['base'])}, {v(p['cap'])}, {n(p['radius'])}{tail}"
    if kind == "cone":
        tail = " open" if p.get("open") else ""
        return (f"cone {{ {v(p['base'])}, {n(p['base_radius'])}, {v(p['cap'])}, "
                f"{n(p['cap_radius'])}{tail}")
    if kind == "disc":
        hole = p.get("hole_radius", 0.0)
        tail = f", {n(hole)}" if hole else ""
        return f"disc {{ {v(p['center'])}, {v(p['normal'])}, {n(p['radius'])}{tail}"
    if kind == "torus":
        return f"torus {{ {n(p['major_radius'])}, {n(p['minor_radius'])}"
    if kind == "triangle":
        return f"triangle {{ {v(p['a'])}, {v(p['b'])}, {v(p['c'])}"
    if kind == "mesh":
        if "file" in p:  # the file's triangles, written out: the .pov reads no files
            from pyrt.meshfile import load_mesh
            from pyrt.scenefile import mesh_file_path

            verts, faces = load_mesh(mesh_file_path(obj, scene_path))
        else:
            verts = np.asarray(p["vertices"], np.float64)
            faces = np.asarray(p["faces"], np.int64)
        vv = ", ".join(v(row) for row in verts)
        ff = ", ".join(v(row) for row in faces)
        return (f"mesh2 {{\n  vertex_vectors {{ {len(verts)}, {vv} }}\n"
                f"  face_indices {{ {len(faces)}, {ff} }}")
    raise ExportError(f"object type {kind!r} has no POV-Ray translation")


def _axis_frame(point, axis) -> np.ndarray:
    """The 4x4 that takes a frame with y along ``axis`` and its origin at ``point`` to the
    object's space (any two unit vectors across the axis: the quadrics are symmetric)."""
    a = np.asarray(axis, np.float64)
    a = a / np.linalg.norm(a)
    least = np.eye(3)[int(np.argmin(np.abs(a)))]
    e1 = np.cross(a, least)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(e1, a)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = e1, a, e2, point
    return m


def _quadric(obj) -> tuple[str, np.ndarray]:
    """POV-Ray's ``quadric`` for the notes' unbounded primitives, in a frame with y along the
    axis: x² + z² − r² = 0, and x² + z² − tan²θ·y² = 0 kept where y > 0 (an intersection with
    the half-space plane { −y, 0 }: its inside is y > 0)."""
    p = obj.params
    n = sdl_number
    if obj.type == "infinite_cylinder":
        r = float(p["radius"])
        text = f"quadric {{ <1, 0, 1>, <0, 0, 0>, <0, 0, 0>, {n(-r * r)}"
        return text, _axis_frame(p["point"], p["axis"])
    k = float(np.tan(np.radians(p["half_angle_deg"]))) ** 2
    text = (f"intersection {{\n  quadric {{ <1, {n(-k)}, 1>, <0, 0, 0>, <0, 0, 0>, 0 }}\n"
            "  plane { <0, -1, 0>, 0 }")
    return text, _axis_frame(p["apex"], p["axis"])


def _beauty_texture(obj) -> str:
    f = obj.finish
    n = sdl_number
    finish = (f"finish {{ ambient {_rgb(f.ambient, 'ambient')} diffuse {n(f.diffuse)} "
              f"brilliance {n(f.brilliance)} phong {n(f.phong)} phong_size {n(f.phong_size)} "
              f"specular {n(f.specular)} roughness {n(f.roughness)} "
              f"reflection {_rgb(f.reflection, 'reflection')} "
              f"emission {_rgb(f.emission, 'emission')} }}")
    return f"texture {{ pigment {{ {_rgb(obj.color, 'color')} }} {finish} }}"


def _matrix(obj, local: np.ndarray | None = None) -> str | None:
    """The object's transform (after ``local``, a frame of the shape itself) as POV-Ray's
    ``matrix``; None when there is neither."""
    from pyrt.math import to_povray_matrix

    m = obj.matrix()
    if local is not None:
        m = local if m is None else m @ local
    if m is None:
        return None
    return f"matrix {sdl_vector(to_povray_matrix(m), 'transform')}"


def to_pov(scene, width: int, height: int, *, aov: str | None = None) -> str:
    """The POV-Ray 3.7 SDL of ``scene`` (a ``pyrt.SceneDescription``) for a ``width`` x
    ``height`` render. ``aov`` = "id", "distance" or "normal" writes that AOV pass instead of
    the lit image (flat emissive pigments, no lights; see povexport.passes)."""
    from pyrt.camera import camera_frame

    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ExportError(f"{name} must be a positive integer, got {value!r}")
    if aov is not None and aov not in passes.AOV_PASSES:
        raise ExportError(f"aov must be one of {', '.join(passes.AOV_PASSES)}, got {aov!r}")
    r = scene.render
    out = [f"// povexport (pyrt): {'lit image' if aov is None else aov + ' pass'}, "
           f"{int(width)}x{int(height)}, POV-Ray 3.7, -A +FN16 File_Gamma=1.0 to match pyrt",
           "#version 3.7;",
           f"global_settings {{ assumed_gamma 1.0 ambient_light {_rgb(r.ambient_light, 'a')} "
           f"max_trace_level {sdl_number(r.max_trace_level)} "
           f"adc_bailout {sdl_number(r.adc_bailout)} }}"]
    out += _camera(scene.camera, int(width), int(height))
    out.append(f"background {{ {_rgb(r.background if aov is None else (0, 0, 0), 'bg')} }}")
    if aov is None:
        for light in scene.lights:
            extra = ""
            if light.fade_power > 0 and abs(light.fade_distance) > 1e-10:
                extra += (f" fade_distance {sdl_number(light.fade_distance)} "
                          f"fade_power {sdl_number(light.fade_power)}")
            if light.shadowless:
                extra += " shadowless"
            out.append(f"light_source {{ {sdl_vector(light.location, 'light location')} "
                       f"color {_rgb(light.color, 'light color')}{extra} }}")
    world_texture = None
    if aov == "distance":
        f = camera_frame(scene.camera, int(width), int(height))
        view = None
        if f.orthographic:
            view = f.direction / np.linalg.norm(f.direction)
        world_texture = passes.distance_texture(f.location, view)
    elif aov == "normal":
        world_texture = passes.normal_texture()
    for k, obj in enumerate(scene.objects):
        label = safe_comment(obj.name)
        out.append(f"// object {k}" + (f": {label}" if label else ""))
        source = obj
        while source.type == "instance":  # the mesh again, written out (no #declare)
            source = scene.objects[source.params["geometry_id"]]
        local = None
        if source.type in ("infinite_cylinder", "infinite_cone"):
            shape, local = _quadric(source)
            body = [shape]
        else:
            body = [_shape(source, scene.path)]
        if aov is None:
            body.append(f"  {_beauty_texture(obj)}")
        elif aov == "id":
            body.append(f"  {passes.id_texture(k)}")
        m = _matrix(obj, local)
        if m:
            body.append(f"  {m}")
        if world_texture is not None:  # after the transform: world space
            body.append(f"  {world_texture}")
        if obj.no_shadow and aov is None:
            body.append("  no_shadow")
        out.append("\n".join(body) + "\n}")
    return "\n".join(out) + "\n"


def export(scene, path: str | os.PathLike, width: int | None = None,
           height: int | None = None, *, aov: str | None = None) -> None:
    """Write :func:`to_pov` to ``path`` atomically (the scene's [render] size by default)."""
    from pyrt.imageio import atomic_path

    w = scene.render.width if width is None else width
    h = scene.render.height if height is None else height
    text = to_pov(scene, w, h, aov=aov)
    with atomic_path(Path(path)) as tmp, open(tmp, "w", encoding="ascii") as fh:
        fh.write(text)
