"""Single-primitive scenes (with and without transforms) shared by the intersection tests."""

import numpy as np

import pyrt
import pyrt.math as pm

TRANSFORM = pm.povray_transform([{"scale": [1.5, 0.7, 1.2]}, {"rotate": [20, 35, -50]},
                                 {"translate": [0.4, -0.3, 0.8]}])


def single(kind: str, transform=None) -> pyrt.Scene:
    s = pyrt.Scene()
    add = {
        "sphere": lambda: s.add_sphere([0.1, -0.2, 0.3], 1.0, transform=transform),
        "plane": lambda: s.add_plane([0.3, 1.0, -0.2], 0.25, transform=transform),
        "box": lambda: s.add_box([-1, -0.5, -0.8], [0.9, 0.6, 1.0], transform=transform),
        "cylinder": lambda: s.add_cylinder([0, -1, 0], [0.3, 1, 0.2], 0.6, transform=transform),
        "open_cylinder": lambda: s.add_cylinder([0, -1, 0], [0.3, 1, 0.2], 0.6, open=True,
                                                transform=transform),
        "cone": lambda: s.add_cone([0, -1, 0], 1.0, [0.2, 1, -0.1], 0.3, transform=transform),
        "pointed_cone": lambda: s.add_cone([0, -1, 0], 0.0, [0, 1, 0], 0.8, transform=transform),
        "disc": lambda: s.add_disc([0, 0.1, 0], [0.2, 1, 0.3], 1.0, 0.3, transform=transform),
        "triangle": lambda: s.add_triangle([-1, -0.8, 0.1], [1, -0.5, -0.2], [0.1, 1, 0.3],
                                           transform=transform),
        "mesh": lambda: s.add_mesh(*octahedron(), transform=transform),
        "torus": lambda: s.add_torus(1.0, 0.3, transform=transform),
        "thin_torus": lambda: s.add_torus(1.0, 0.02, transform=transform),
        "spindle_torus": lambda: s.add_torus(0.5, 0.8, transform=transform),
        "infinite_cylinder": lambda: s.add_infinite_cylinder([0.1, 0, -0.2], [0.3, 1, 0.2], 0.7,
                                                             transform=transform),
        "infinite_cone": lambda: s.add_infinite_cone([0, -0.8, 0.1], [0.1, 1, -0.2], 35,
                                                     transform=transform),
    }[kind]
    add()
    return s


KINDS = ["sphere", "plane", "box", "cylinder", "open_cylinder", "cone", "pointed_cone", "disc",
         "triangle", "mesh", "torus", "thin_torus", "spindle_torus", "infinite_cylinder",
         "infinite_cone"]


def octahedron():
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return v, f


def random_rays(rng, n, near=2.0, far=100.0, size=1.0):
    """Origins at distances near..far (in object sizes) aimed near the object's centre."""
    dist = rng.uniform(near, far, n) * size
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    o = u * dist[:, None]
    target = rng.normal(scale=0.8 * size, size=(n, 3))
    d = (target - o) * rng.uniform(0.1, 10, n)[:, None]  # any length
    return o, d
