"""Mesh files (OBJ, PLY, STL, glTF/GLB, OFF, …) read through trimesh (the ``mesh`` extra)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def _trimesh():
    try:
        import trimesh
    except ImportError:
        raise ImportError("reading mesh files needs trimesh: pip install 'pyrt-opencl[mesh]'") \
            from None
    return trimesh


def is_trimesh(obj) -> bool:
    """A trimesh.Trimesh (or anything with (V, 3) ``vertices`` and (F, 3) ``faces``)."""
    return hasattr(obj, "vertices") and hasattr(obj, "faces") and not isinstance(obj, np.ndarray)


def load_mesh(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3) float64, faces (F, 3) int64) of the mesh file at ``path``; a scene
    file with several meshes is merged into one, in the file's own coordinates. ValueError
    naming the file when it is missing, unreadable or holds no triangles."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"mesh file {os.fspath(p)!r} does not exist")
    trimesh = _trimesh()
    try:
        mesh = trimesh.load(p, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds for a bad file
        raise ValueError(f"mesh file {os.fspath(p)!r} could not be read: {exc}") from None
    faces = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))))
    vertices = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), dtype=np.float64)
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise ValueError(f"mesh file {os.fspath(p)!r} holds no triangles")
    return vertices, faces.astype(np.int64)
