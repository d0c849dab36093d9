"""Scene.iter_cast_rays: slices of the first axis give exactly the whole batch's answers."""

import numpy as np
import pytest

import pyrt

trimesh = pytest.importorskip("trimesh")


@pytest.fixture(scope="module")
def scene():
    s = pyrt.Scene()
    ico = trimesh.creation.icosphere(subdivisions=3)
    s.add_mesh(ico.vertices, ico.faces)
    s.add_sphere([1.5, 0.3, 0.0], 0.4)
    s.add_torus(0.8, 0.2, transform=pyrt.math.translate([-1.2, 0.0, 0.5]))
    return s


KEYS = ("t_hit", "hit", "geometry_ids", "primitive_ids", "primitive_uvs", "primitive_normals",
        "front_face")


def _assemble(pieces, shape, like):
    """The slices written into whole arrays, as a user streaming to disk would."""
    out = {k: np.full(shape + like[k].shape[len(shape):], -7, like[k].dtype) for k in KEYS}
    covered = np.zeros(shape[0], int)
    for part, hits in pieces:
        assert hits.t_hit.shape == (part.stop - part.start, *shape[1:])
        covered[part] += 1
        for k in KEYS:
            out[k][part] = hits[k]
    assert (covered == 1).all()  # every row once, in order
    return out


def _same(a, b):
    for k in KEYS:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@pytest.mark.parametrize("chunk", [1, 37, 4096, 10**9])
def test_image_shaped_camera_rays_in_slices(scene, dtype, chunk):
    """(H, W, 3) camera rays (the whole batch is traced in 4x4 tiles, slices of odd row counts
    are not): one broadcast origin, a tmax per pixel, an active mask."""
    h, w = 24, 32
    rng = np.random.default_rng(5)
    y, x = np.mgrid[0:h, 0:w]
    d = np.stack([(x - w / 2) / w, (y - h / 2) / h, np.ones_like(x, float)], -1)
    o = np.array([0.0, 0.0, -4.0])
    tmax = rng.uniform(3.0, 9.0, (h, w))
    active = rng.random((h, w)) > 0.1
    whole = scene.cast_rays(origins=o, directions=d, tmax=tmax, active=active, dtype=dtype)
    pieces = list(scene.iter_cast_rays(origins=o, directions=d, tmax=tmax, active=active,
                                       dtype=dtype, chunk_size=chunk * w))
    assert len(pieces) == -(-h // max(1, min(chunk, h)))
    _same(_assemble(pieces, (h, w), whole), whole)
    assert whole.hit.sum() > 100  # the rays meet the objects: the comparison has teeth


def test_memmap_rays_and_points(scene, tmp_path, rng):
    n = 5000
    rays = np.lib.format.open_memmap(tmp_path / "rays.npy", "w+", np.float32, (n, 6))
    rays[:, :3] = rng.uniform(-3, 3, (n, 3))
    rays[:, 3:] = rng.normal(size=(n, 3))
    rays.flush()
    back = np.load(tmp_path / "rays.npy", mmap_mode="r")
    whole = scene.cast_rays(np.asarray(back), return_points=True)
    t = np.lib.format.open_memmap(tmp_path / "t.npy", "w+", np.float32, (n,))
    points = np.empty((n, 3), np.float32)
    pieces = []
    for part, hits in scene.iter_cast_rays(back, chunk_size=999, return_points=True):
        t[part] = hits.t_hit
        points[part] = hits.points
        pieces.append((part, hits))
    t.flush()
    np.testing.assert_array_equal(np.load(tmp_path / "t.npy"), whole.t_hit)
    np.testing.assert_array_equal(points, whole.points)
    _same(_assemble(pieces, (n,), whole), whole)
    assert [p.start for p, _ in pieces] == list(range(0, n, 999))


def test_surface_false_and_scalar_windows(scene, rng):
    d = rng.normal(size=(300, 3))
    whole = scene.cast_rays(origins=[0.1, 0.2, -5.0], directions=d, tmin=0.5, surface=False)
    pieces = list(scene.iter_cast_rays(origins=[0.1, 0.2, -5.0], directions=d, tmin=0.5,
                                       surface=False, chunk_size=64))
    t = np.concatenate([h.t_hit for _, h in pieces])
    ids = np.concatenate([h.geometry_ids for _, h in pieces])
    np.testing.assert_array_equal(t, whole.t_hit)
    np.testing.assert_array_equal(ids, whole.geometry_ids)
    assert "primitive_normals" not in pieces[0][1]


def test_bad_input_is_refused_at_the_call(scene):
    d = np.zeros((10, 3))
    with pytest.raises(ValueError, match="single ray has none"):
        scene.iter_cast_rays(origins=[0, 0, 0], directions=[0, 0, 1])
    with pytest.raises(ValueError, match=r"directions must have shape \(\.\.\., 3\)"):
        scene.iter_cast_rays(origins=[0, 0, 0], directions=np.zeros((10, 4)))
    with pytest.raises(ValueError, match="do not broadcast"):
        scene.iter_cast_rays(origins=np.zeros((3, 3)), directions=d)
    with pytest.raises(ValueError, match="tmax must be a scalar or broadcast"):
        scene.iter_cast_rays(origins=[0, 0, 0], directions=d, tmax=np.ones(7))
    with pytest.raises(ValueError, match="chunk_size must be at least 1"):
        scene.iter_cast_rays(origins=[0, 0, 0], directions=d, chunk_size=0)
    with pytest.raises(TypeError, match="chunk_size must be a positive int"):
        scene.iter_cast_rays(origins=[0, 0, 0], directions=d, chunk_size=2.5)
    with pytest.raises(TypeError, match="surface must be True or False"):
        scene.iter_cast_rays(origins=[0, 0, 0], directions=d, surface="yes")
    with pytest.raises(ValueError, match="either rays or origins"):
        scene.iter_cast_rays(np.zeros((4, 6)), origins=[0, 0, 0])
    # values are checked as each slice is traced, with cast_rays' messages
    it = scene.iter_cast_rays(origins=[0, 0, 0], directions=d + 1, tmin=np.where(
        np.arange(10) == 7, np.nan, 0.0), chunk_size=5)
    next(it)
    list(it)  # a NaN window empties its own ray only (cast_rays' rule), no raise
