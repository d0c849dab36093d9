"""Scene.contains: the analytic inside tests against the kernels' crossing parity (a method
that shares nothing with them: rays from each point in three random directions, whose
crossings the kernels count), hand-placed points for the half-spaces and the unbounded shapes,
POV-Ray's own `inside()` for a transformed cone and torus, and meshes against the sphere they
approximate."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import pyrt
from pyrt.math.povray import povray_rotate, povray_translate
from pyrt.math.transforms import scale

BOUNDED = {
    "sphere": lambda s, xf: s.add_sphere([0.2, -0.1, 0.3], 0.9, transform=xf),
    "box": lambda s, xf: s.add_box([-0.7, -0.5, -0.9], [0.8, 0.6, 0.4], transform=xf),
    "cylinder": lambda s, xf: s.add_cylinder([0, -0.8, 0], [0.3, 0.9, 0.1], 0.5, transform=xf),
    "cone": lambda s, xf: s.add_cone([0, -0.8, 0], 0.8, [0.1, 0.9, 0.2], 0.2, transform=xf),
    "torus": lambda s, xf: s.add_torus(0.7, 0.25, transform=xf),
}
TRANSFORMS = {"untransformed": None,
              "transformed": povray_translate([0.3, -0.2, 0.5]) @ povray_rotate([30, 50, 10])
              @ scale([1.4, 0.8, 1.1])}


def _parity(scene, points, rng, dtype):
    """Inside by the kernels: odd crossing counts along a majority of three random rays."""
    votes = 0
    for _ in range(3):
        d = rng.normal(size=3)
        votes += scene.count_intersections(origins=points, directions=d, dtype=dtype) % 2
    return votes >= 2


@pytest.mark.parametrize("xf", TRANSFORMS.values(), ids=TRANSFORMS.keys())
@pytest.mark.parametrize("kind", BOUNDED)
def test_bounded_solids_agree_with_crossing_parity(kind, xf, rng):
    s = pyrt.Scene()
    BOUNDED[kind](s, xf)
    p = rng.uniform(-2, 2, size=(4000, 3))
    inside = s.contains(p)
    np.testing.assert_array_equal(inside, _parity(s, p, rng, np.float64))
    assert 30 < inside.sum() < 3970


def test_open_shapes_hold_their_capped_solid_as_in_povray():
    s = pyrt.Scene()
    s.add_cylinder([0, 0, 0], [0, 2, 0], 1.0, open=True)
    s.add_cone([5, 0, 0], 1.0, [5, 2, 0], 0.5, open=True)
    p = [[0, 1, 0.9], [0, 1, 1.1], [0, -0.1, 0], [5, 1.9, 0.5], [5, 1.9, 0.6], [5, 0.1, 0.9]]
    np.testing.assert_array_equal(s.contains(p), [True, False, False, True, False, True])


def test_half_spaces_and_unbounded_shapes():
    s = pyrt.Scene()
    s.add_plane([0, 2, 0], 1)  # y < 1 (the normal is normalised first)
    np.testing.assert_array_equal(s.contains([[0, 0.9, 0], [7, 1.1, -3], [1e6, -5, 1e6]]),
                                  [True, False, True])
    s = pyrt.Scene()
    s.add_disc([0, 0, 3], [0, 0, 1], 0.5)  # POV-Ray: the side opposite the normal, z < 3
    np.testing.assert_array_equal(s.contains([[9, 9, 2.9], [0, 0, 3.1]]), [True, False])
    s = pyrt.Scene()
    s.add_infinite_cylinder([1, 0, 0], [0, 0, 2], 0.5)
    np.testing.assert_array_equal(s.contains([[1.4, 0, 1e5], [1.6, 0, 0], [1, 0.49, -7]]),
                                  [True, False, True])
    s = pyrt.Scene()
    s.add_infinite_cone([0, 0, 0], [0, 1, 0], 45.0, transform=povray_translate([0, 1, 0]))
    # the nappe the axis points into, apex at y = 1: |x| < y - 1 there
    np.testing.assert_array_equal(s.contains([[0, 2, 0.9], [0, 2, 1.1], [0, 0, 0.5],
                                              [300, 302, 0]]), [True, False, False, True])
    s = pyrt.Scene()
    s.add_triangle([0, 0, 0], [1, 0, 0], [0, 1, 0])
    assert not s.contains([[0.2, 0.2, 0.0], [0.2, 0.2, -1e-3]]).any()


@pytest.mark.parametrize("lanes", ["packets", "one lane"])
def test_meshes_by_parity_along_a_fixed_direction(dtype, lanes, rng, monkeypatch):
    from pyrt import queries

    if lanes == "one lane":
        monkeypatch.setattr(queries, "lanes", lambda cd, precision="float32": 1)
    m = trimesh.creation.icosphere(subdivisions=3)
    s = pyrt.Scene()
    k = s.add_mesh(np.asarray(m.vertices), np.asarray(m.faces))
    s.add_instance(k, povray_translate([3, 0, 0]))  # a second sphere, shared faces
    s.add_sphere([0, 0, 0], 0.5)  # inside the first mesh: overlapping solids
    p = rng.uniform(-1.5, 4.5, size=(3000, 3)) * [1, 0.4, 0.4]
    r = np.minimum(np.linalg.norm(p, axis=1), np.linalg.norm(p - [3, 0, 0], axis=1))
    p = p[(r < 0.95) | (r > 1.05)]  # away from the band between the facets and the sphere
    np.testing.assert_array_equal(s.contains(p, dtype=dtype), r[(r < 0.95) | (r > 1.05)] < 1)
    # rays aimed at the mesh's vertices (exactly through them: tests/test_crossing_counts.py)
    # from just inside and just outside
    v = np.asarray(m.vertices)
    assert s.contains(v * 0.97, dtype=dtype).all()
    assert not s.contains(v * 1.03, dtype=dtype).any()


@pytest.mark.parametrize("xf", TRANSFORMS.values(), ids=TRANSFORMS.keys())
def test_a_lone_mesh_takes_the_counts_path_with_the_same_answers(dtype, xf, rng):
    """A scene of one mesh is answered from its crossing counts (points outside the box
    around its bounding sphere skipped, the others sorted by grid cell): the same answers as the general path (the mesh
    beside a sphere far away) and as the sphere the mesh approximates, mapped back."""
    m = trimesh.creation.icosphere(subdivisions=3)
    lone, pair = pyrt.Scene(), pyrt.Scene()
    for s in (lone, pair):
        s.add_mesh(np.asarray(m.vertices), np.asarray(m.faces), transform=xf)
    pair.add_sphere([1e3, 0, 0], 1.0)
    world = rng.uniform(-2.5, 2.5, size=(5000, 3))
    local = world if xf is None else world @ np.linalg.inv(xf)[:3, :3].T + \
        np.linalg.inv(xf)[:3, 3]
    r = np.linalg.norm(local, axis=1)
    world, r = world[(r < 0.95) | (r > 1.05)], r[(r < 0.95) | (r > 1.05)]
    got = lone.contains(world, dtype=dtype)
    np.testing.assert_array_equal(got, r < 1)
    np.testing.assert_array_equal(got, pair.contains(world, dtype=dtype))
    assert 100 < got.sum() < len(got) - 100


def test_votes_bridge_a_hole_in_a_mesh(rng):
    """An icosphere with a cap cut off (y > 0.85): one parity ray per point is wrong where it
    leaves through the hole (the default direction points up), a majority of 7 is wrong only
    for points that see the hole along most of them."""
    m = trimesh.creation.icosphere(subdivisions=3)
    s = pyrt.Scene()
    s.add_mesh(np.asarray(m.vertices), np.asarray(m.faces)[m.triangles_center[:, 1] < 0.85])
    p = rng.uniform(-1, 1, size=(3000, 3))
    p = p[np.linalg.norm(p, axis=1) < 0.9]  # all inside the sphere
    wrong = {n: int((~s.contains(p, nsamples=n)).sum()) for n in (1, 7)}
    assert wrong[1] > 0.05 * len(p)
    assert wrong[7] < 0.01 * len(p)
    # the general path (the mesh beside a sphere far away) votes alike
    pair = pyrt.Scene()
    pair.add_mesh(np.asarray(m.vertices), np.asarray(m.faces)[m.triangles_center[:, 1] < 0.85])
    pair.add_sphere([1e3, 0, 0], 1.0)
    for n in (1, 7):
        np.testing.assert_array_equal(pair.contains(p, nsamples=n), s.contains(p, nsamples=n))
    dirs = pyrt.occupancy.mesh_directions(7)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1)
    assert np.abs(dirs).max() < 0.999  # none along an axis
    # a closed mesh: the same answer whatever the number of rays
    closed = pyrt.Scene()
    closed.add_mesh(np.asarray(m.vertices), np.asarray(m.faces))
    np.testing.assert_array_equal(closed.contains(p, nsamples=5), closed.contains(p))
    np.testing.assert_array_equal(closed.compute_occupancy(p), closed.contains(p))


def test_povray_inside_agrees(tmp_path, rng):
    """POV-Ray's `inside(object, point)` for a transformed cone, torus, box and open
    cylinder and a disc, written out by the binary (#fopen/#write) and compared with
    pyrt's."""
    import shutil
    import subprocess

    if shutil.which("povray") is None:
        pytest.fail("povray is not installed (Debian package povray)")
    xf = povray_translate([0.3, -0.2, 0.5]) @ povray_rotate([30, 50, 10])
    p = (rng.uniform(-1.2, 1.2, size=(600, 3)) + [0.3, -0.2, 0.5]).round(4)
    shapes = {"cone { <0, -0.8, 0>, 0.8, <0.1, 0.9, 0.2>, 0.2 rotate <30, 50, 10> "
              "translate <0.3, -0.2, 0.5> }": lambda s: s.add_cone(
                  [0, -0.8, 0], 0.8, [0.1, 0.9, 0.2], 0.2, transform=xf),
              "torus { 0.7, 0.25 rotate <30, 50, 10> translate <0.3, -0.2, 0.5> }":
                  lambda s: s.add_torus(0.7, 0.25, transform=xf),
              "box { <-0.7, -0.5, -0.9>, <0.8, 0.6, 0.4> rotate <30, 50, 10> "
              "translate <0.3, -0.2, 0.5> }": lambda s: s.add_box(
                  [-0.7, -0.5, -0.9], [0.8, 0.6, 0.4], transform=xf),
              # the two whose POV-Ray insides surprise: an open cylinder's capped solid, a
              # disc's half-space
              "cylinder { <0, -0.8, 0>, <0.3, 0.9, 0.1>, 0.5 open rotate <30, 50, 10> "
              "translate <0.3, -0.2, 0.5> }": lambda s: s.add_cylinder(
                  [0, -0.8, 0], [0.3, 0.9, 0.1], 0.5, open=True, transform=xf),
              "disc { <0.3, -0.2, 0.5>, <0.2, 1, 0.3>, 0.8, 0.2 }": lambda s: s.add_disc(
                  [0.3, -0.2, 0.5], [0.2, 1, 0.3], 0.8, 0.2)}
    for i, (sdl, add) in enumerate(shapes.items()):
        points = ",\n".join(f"<{x}, {y}, {z}>" for x, y, z in p)
        out = tmp_path / f"inside{i}.txt"
        pov = tmp_path / f"inside{i}.pov"
        pov.write_text(f"#declare O = {sdl}\n#declare P = array[{len(p)}] {{ {points} }}\n"
                       f'#fopen F "{out}" write\n'
                       f"#for (I, 0, {len(p) - 1}) #write (F, inside(O, P[I]), \"\\n\") #end\n"
                       "#fclose F\ncamera { location <0, 0, -5> look_at 0 }\n")
        subprocess.run(["povray", "-D", "+W8", "+H8", f"+I{pov}", f"+O{tmp_path / 'x.png'}",
                        "+FN", "-GA"], check=True, capture_output=True, cwd=tmp_path,
                       timeout=60)
        theirs = np.array([float(x) > 0.5 for x in out.read_text().split()])
        assert len(theirs) == len(p)
        assert 10 < theirs.sum() < len(p) - 10
        s = pyrt.Scene()
        add(s)
        np.testing.assert_array_equal(s.contains(p), theirs)


def test_bad_points():
    s = pyrt.Scene()
    s.add_sphere([0, 0, 0], 1)
    with pytest.raises(ValueError, match=r"points must have shape \(\.\.\., 3\)"):
        s.contains(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="points must be finite"):
        s.contains([[0, 0, np.nan]])
    with pytest.raises(TypeError, match="points must be numeric"):
        s.contains("origin")
    with pytest.raises(ValueError, match="nsamples must be an odd positive integer"):
        s.contains([[0, 0, 0]], nsamples=2)
    with pytest.raises(TypeError, match="nsamples must be an odd positive integer"):
        s.contains([[0, 0, 0]], nsamples=1.0)
