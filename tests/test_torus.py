"""The torus (issue 4): accuracy against pyrt.reference (companion-matrix roots polished in
long double, another road than the kernel's Ferrari) on the issue's sweep, the hard rays kept
as exact literals, grazing rays, spindle tori, the ERRATA rows of 5.2.5/5.2.6, bad input."""

import numpy as np
import pytest

import pyrt
import pyrt.math as pm
from pyrt import precision
from pyrt import reference as ref

# (median, 99.9th percentile, max) of the relative error of t: issue 4's table
BOUNDS = {np.float32: (1e-7, 1e-6, 1e-5), np.float64: (4e-16, 2e-15, 2e-14)}


@pytest.fixture(params=["float32", "float32 kernels", "float64"])
def spindle_dtype(request, cd, monkeypatch):
    """(dtype, float32 kernels?) for spindle tori: a float32 query (traced by the float64
    kernels on a device with fp64, precision.kernel_precision), the float32 kernels themselves
    (what a device without fp64 runs: the promotion switched off), float64."""
    if request.param == "float64":
        if not cd.has_fp64:
            pytest.skip(f"{cd.name} has no cl_khr_fp64")
        return np.float64, False
    kernels = request.param == "float32 kernels" or not cd.has_fp64
    if kernels:
        monkeypatch.setattr(precision, "FLOAT32_TORUS_RATIO", np.inf)
    return np.float32, kernels


def sweep_rays(rng, n, big, small):
    """Origins 5 to 500 (R + r) away, aimed into the torus's bounding box (the same sweep as
    benchmarks/torus_accuracy.py; not imported from there: open3d's dependency dash installs
    a top-level package of that name)."""
    rb = big + small
    dist = rng.uniform(5, 500, n) * rb
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    o = u * dist[:, None]
    return o, rng.uniform(-1, 1, (n, 3)) * [rb, small, rb] - o


@pytest.mark.parametrize("big", [1e-3, 1.0, 1e4], ids=["R=1e-3", "R=1", "R=1e4"])
@pytest.mark.parametrize("ratio", [0.01, 0.25, 0.9])
def test_accuracy_sweep_meets_the_issue_bounds(big, ratio, dtype, cd):
    rng = np.random.default_rng(int(ratio * 100) + int(np.log10(big) + 10))
    scene = pyrt.Scene()
    scene.add_torus(big, big * ratio)
    o, d = (a.astype(dtype) for a in sweep_rays(rng, 1500, big, big * ratio))
    rel = 1e-5 if dtype == np.float32 else 1e-12
    # tangency anywhere along the ray (the tube grazed before or after the first crossing)
    ok, (t_ref, g_ref, _, n_ref) = ref.stable_rays(scene.objects, o, d, rel, same_count=True)
    assert ok.mean() > 0.9
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    np.testing.assert_array_equal(hits.geometry_ids[ok], g_ref[ok])  # no wrong hit/miss
    both = ok & (g_ref >= 0)
    assert both.sum() > 50
    err = np.abs(hits.t_hit[both] - t_ref[both]) / t_ref[both]
    med, q999, worst = BOUNDS[dtype]
    assert np.median(err) <= med and np.quantile(err, 0.999) <= q999 and err.max() <= worst, \
        np.quantile(err, [0.5, 0.999, 1])
    n = hits.primitive_normals[both].astype(float)
    angle = np.arctan2(np.linalg.norm(np.cross(n, n_ref[both]), axis=1),
                       np.einsum("ij,ij->i", n, n_ref[both]))
    assert np.quantile(angle, 0.999) <= (1e-5 if dtype == np.float32 else 1e-10)


def test_all_crossings_are_each_polished(dtype, cd):
    rng = np.random.default_rng(5)
    scene = pyrt.Scene()
    scene.add_torus(1.0, 0.4)
    o, d = (a.astype(dtype) for a in sweep_rays(rng, 1500, 1.0, 0.4))
    rel = 1e-5 if dtype == np.float32 else 1e-12
    ok, _ = ref.stable_rays(scene.objects, o, d, rel, same_count=True)
    c = ref.crossings(scene.objects, o, d)
    counts = scene.count_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    np.testing.assert_array_equal(counts[ok], ref.count(c, len(o))[ok])
    assert (counts[ok] == 4).sum() > 50 and (counts[ok] == 2).sum() > 50
    lst = scene.list_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    tol = 3e-6 if dtype == np.float32 else 1e-14
    for i in np.flatnonzero(ok & (counts == 4))[:200]:
        got = lst.t_hit[lst.ray_splits[i]:lst.ray_splits[i + 1]]
        want = np.sort(c.t[(c.ray == i) & (c.t > 0)])
        np.testing.assert_allclose(got, want, rtol=tol)


@pytest.mark.parametrize("mixed", [False, True], ids=["torus-only", "with-a-sphere"])
def test_closest_and_any_hit_agree_with_the_listed_crossings_in_any_window(mixed, dtype, cd):
    """cast_rays polishes a torus's roots nearest first and stops once no later root can come
    before the best (scene.cl, pyrt_closest_torus): its t must be exactly the smallest of the
    listed crossings (each root polished) in the ray's window, for windows that open and close
    between crossings, and tori turned and scaled."""
    rng = np.random.default_rng(11)
    scene = pyrt.Scene()
    scene.add_torus(1.0, 0.4)
    scene.add_torus(0.5, 0.1, transform=pm.povray_transform(
        [{"scale": [1, 2, 1]}, {"rotate": [70, 0, 20]}, {"translate": [0.2, 0.1, 0]}]))
    if mixed:  # the every-type program (and its top level) instead of the torus-only one
        scene.add_sphere([3, 0, 0], 0.2)
    o, d = (a.astype(dtype) for a in sweep_rays(rng, 3000, 1.0, 0.4))
    lst = scene.list_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    counts = np.diff(lst.ray_splits)
    assert (counts >= 4).sum() > 100
    # tmin before, at or just past the first listed crossing (or 0), so that the closest hit
    # must sometimes pass over roots; tmax infinite or anywhere from tmin on
    first = lst.t_hit[lst.ray_splits[:-1][counts > 0]]
    tmin = np.zeros(len(o), dtype)
    tmin[counts > 0] = first * rng.choice([0.5, 1.0, 1.0001], (counts > 0).sum())
    tmax = np.where(rng.random(len(o)) < 0.5, np.inf, tmin + rng.uniform(0, 3, len(o)))
    hits = scene.cast_rays(origins=o, directions=d, tmin=tmin, tmax=tmax.astype(dtype),
                           dtype=dtype, device=cd)
    want = np.full(len(o), np.inf)
    for i in np.flatnonzero(counts):
        t = lst.t_hit[lst.ray_splits[i]:lst.ray_splits[i + 1]]
        t = t[(t > tmin[i]) & (t < tmax[i])]
        want[i] = t.min() if len(t) else np.inf
    np.testing.assert_array_equal(hits.t_hit, want.astype(dtype))
    assert np.isfinite(want).sum() > 1000 and (tmin > 0).sum() > 1000
    # any hit polishes roots in turn too (scene.cl, pyrt_torus_any): occluded exactly where a
    # listed crossing lies in the window
    occ = scene.test_occlusions(origins=o, directions=d, tmin=tmin, tmax=tmax.astype(dtype),
                                dtype=dtype, device=cd)
    np.testing.assert_array_equal(occ, np.isfinite(want))


# Hard rays as exact literals: (origin, direction, tmin, expected t worked out by hand or None
# for a miss, expected crossing count in (tmin, inf)). Torus R = 1, r = 0.25.
HARD = [
    # through the centre in the ring's plane: four crossings at 5 ± 1.25, 5 ± 0.75
    ((0.0, 0.0, -5.0), (0.0, 0.0, 1.0), 0.0, 3.75, 4),
    # along the axis through the hole: a ring torus is missed
    ((0.0, 5.0, 0.0), (0.0, -1.0, 0.0), 0.0, None, 0),
    # just below the top circle (y = r − 1e-4): two shallow chords around x = ±1
    ((-5.0, 0.2499, 0.0), (1.0, 0.0, 0.0), 0.0, 4.0 - np.sqrt(0.25**2 - 0.2499**2), 4),
    # just above the top circle: a miss
    ((-5.0, 0.2501, 0.0), (1.0, 0.0, 0.0), 0.0, None, 0),
    # just inside the outer equator (z = R + r − 1e-4): one shallow chord
    ((-5.0, 0.0, 1.2499), (1.0, 0.0, 0.0), 0.0, 5.0 - np.sqrt(1.25**2 - 1.2499**2), 2),
    # just outside it: a miss
    ((-5.0, 0.0, 1.2501), (1.0, 0.0, 0.0), 0.0, None, 0),
    # far origin (10^5 sizes), d not unit (t in units of |d|)
    ((0.0, 0.0, -1.0e5), (0.0, 0.0, 2.0), 0.0, (1.0e5 - 1.25) / 2, 4),
    # origin on the surface (outer equator), leaving it inward: the next crossing is at 0.5
    ((1.25, 0.0, 0.0), (-1.0, 0.0, 0.0), 1e-3, 0.5, 3),
    # horizontal rays (q = 0 up to rounding, a symmetric root set) through the outer tube
    # only, missed in float64 (1.105…) and float32 (1.147…) while Ferrari chose v by the
    # reference's relative backward error: z = ±√(ρ² − x²), ρ = 1 + √(r² − y²)
    ((1.105105105105105, 0.1, -5.0), (0.0, 0.0, 1.0), 0.0,
     5.0 - np.sqrt((1.0 + np.sqrt(0.0525)) ** 2 - 1.105105105105105 ** 2), 2),
    ((1.1471471471471473, 0.1, -5.0), (0.0, 0.0, 1.0), 0.0,
     5.0 - np.sqrt((1.0 + np.sqrt(0.0525)) ** 2 - 1.1471471471471473 ** 2), 2),
]


@pytest.mark.parametrize("case", range(len(HARD)))
def test_hard_rays(case, dtype, cd):
    o, d, tmin, t_want, n_want = HARD[case]
    scene = pyrt.Scene()
    scene.add_torus(1.0, 0.25)
    kw = dict(origins=np.array([o]), directions=np.array([d]), tmin=tmin, dtype=dtype,
              device=cd)
    hits = scene.cast_rays(**kw)
    count = scene.count_intersections(**kw)
    ref_t, ref_g, _, _ = ref.closest(ref.crossings(scene.objects, kw["origins"],
                                                   kw["directions"]), 1, tmin)
    if t_want is None:
        assert not hits.hit[0] and ref_g[0] == -1
    else:
        tol = 2e-6 if dtype == np.float32 else 1e-12
        np.testing.assert_allclose(hits.t_hit[0], ref_t[0], rtol=tol)
        np.testing.assert_allclose(hits.t_hit[0], t_want, rtol=max(tol, 1e-9))
    assert count[0] == n_want


@pytest.mark.parametrize("heading", [(0.0, 1.0), (0.6, 0.8)], ids=["along-z", "oblique"])
@pytest.mark.parametrize("height", [0.0, 0.1, -0.2])
def test_horizontal_rays_meet_the_tube_where_the_closed_form_says(heading, height, dtype, cd):
    """Rays with d·y = 0 (every middle image row of a camera level with the ring) make a
    symmetric root set, so the depressed quartic's q is 0 up to rounding: the case where a
    relative backward-error choice in Ferrari picked the noisy q/(2s) and lost hits. Along the
    ray, ρ² = b² + (t − 5)² (b: the offset from the axis), so the crossings are
    t = 5 ± √(ρ² − b²) for ρ = R ± √(r² − y²)."""
    scene = pyrt.Scene()
    scene.add_torus(1.0, 0.25)
    d = np.array([heading[0], 0.0, heading[1]])
    side = np.array([heading[1], 0.0, -heading[0]])  # horizontal, perpendicular to d
    b = np.linspace(-1.3, 1.3, 521)
    o = b[:, None] * side + [0.0, height, 0.0] - 5.0 * d
    half = np.sqrt(0.25**2 - height**2)
    outer, inner = 1.0 + half, 1.0 - half
    # leave out rays within 1e-4 of tangency (their hit/miss is conditioned like √eps)
    keep = (np.abs(np.abs(b) - outer) > 1e-4) & (np.abs(np.abs(b) - inner) > 1e-4)
    o, b = o[keep], b[keep]
    dirs = np.broadcast_to(d, o.shape)
    hits = scene.cast_rays(origins=o, directions=dirs, dtype=dtype, device=cd)
    count = scene.count_intersections(origins=o, directions=dirs, dtype=dtype, device=cd)
    meets = np.abs(b) < outer
    want_t = np.where(meets, 5.0 - np.sqrt(np.maximum(outer**2 - b**2, 0.0)), np.inf)
    want_n = 2 * meets + 2 * (np.abs(b) < inner)
    np.testing.assert_array_equal(hits.hit, meets)
    np.testing.assert_array_equal(count, want_n)
    tol = 2e-6 if dtype == np.float32 else 1e-12
    np.testing.assert_allclose(hits.t_hit[meets], want_t[meets], rtol=tol)


@pytest.mark.parametrize("azimuth", [0.0, 0.7])
def test_vertical_rays_meet_the_tube_where_the_closed_form_says(azimuth, dtype, cd):
    """Rays parallel to the axis: ρ = |b| stays fixed, so (|b| − R)² + y² = r² is a quadratic
    in y twice over, a biquadratic (q = 0) again: the old choice of v lost 7-9 % of these hits
    in both precisions. Crossings at y = ±√(r² − (|b| − R)²), t = 5 − y for the first."""
    scene = pyrt.Scene()
    scene.add_torus(1.0, 0.25)
    b = np.linspace(-1.3, 1.3, 1001)
    b = b[np.abs(np.abs(np.abs(b) - 1.0) - 0.25) > 1e-4]  # not within 1e-4 of tangency
    o = np.stack([b * np.cos(azimuth), np.full_like(b, 5.0), b * np.sin(azimuth)], 1)
    d = np.broadcast_to([0.0, -1.0, 0.0], o.shape)
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    count = scene.count_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    meets = np.abs(np.abs(b) - 1.0) < 0.25
    np.testing.assert_array_equal(hits.hit, meets)
    np.testing.assert_array_equal(count, 2 * meets)
    want = 5.0 - np.sqrt(0.25**2 - (np.abs(b[meets]) - 1.0) ** 2)
    tol = 1e-6 if dtype == np.float32 else 1e-12
    np.testing.assert_allclose(hits.t_hit[meets], want, rtol=tol)


def test_the_celeritas_toroid_case(dtype, cd):
    """celeritas PR #2451: Toroid(143.0, 113.2, 113.2), a ray from inside the tube in its
    equatorial plane; naive Ferrari returned 32235.5 instead of 103.849237 (their axis z,
    ours y: y and z swapped)."""
    scene = pyrt.Scene()
    scene.add_torus(143.0, 113.2)
    o = np.array([[160.371250, -0.000241, -6.351337]])
    d = np.array([[0.852793, -0.000020, -0.522249]])
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    t_ref, _, _, _ = ref.closest(ref.crossings(scene.objects, o, d), 1)
    np.testing.assert_allclose(hits.t_hit[0], t_ref[0], rtol=1e-6 if dtype == np.float32
                               else 1e-13)
    np.testing.assert_allclose(hits.t_hit[0], 103.849237, rtol=1e-6)


@pytest.mark.parametrize("offset", [1e-3, 1e-5, 0.0, -1e-5])
def test_grazing_the_top_circle_reports_hits_near_the_tangent_point(offset, dtype, cd):
    """A ray along x at height y = r + offset. Its conditioning is √eps-like, so only this is
    asked: a reported hit lies within a small distance of the tangent points x = ±R, and a
    clear miss (offset 1e-3) is a miss."""
    scene = pyrt.Scene()
    scene.add_torus(1.0, 0.25)
    o = np.array([[-5.0, 0.25 + offset, 0.0]])
    d = np.array([[1.0, 0.0, 0.0]])
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    if offset >= 1e-3:
        assert not hits.hit[0]
    if hits.hit[0]:
        x = -5.0 + hits.t_hit[0]
        # below the top, the true crossing is √(2·r·depth) from the tangent point
        reach = np.sqrt(2 * 0.25 * max(-offset, 0.0))
        assert abs(abs(x) - 1.0) < reach + (0.01 if dtype == np.float32 else 1e-4)


def test_spindle_torus_has_no_inner_lemon(spindle_dtype, cd):
    """R = 0.5, r = 0.8: along the x axis the surface (√(x²+z²) − R)² + y² = r² is met only at
    x = ±1.3; the quartic's other factor would add phantom crossings at x = ±0.3."""
    dtype = spindle_dtype[0]
    scene = pyrt.Scene()
    scene.add_torus(0.5, 0.8)
    o, d = np.array([[-5.0, 0, 0]]), np.array([[1.0, 0, 0]])
    lst = scene.list_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    np.testing.assert_allclose(lst.t_hit, [3.7, 6.3], rtol=1e-6)
    # parallel to the axis at x = 0.05: the apple's dimple region is met where
    # (0.05 − R)² + y² = r²; the lemon's (0.05 + R)² + y² = r² must not appear
    lst = scene.list_intersections(origins=[[0.05, 5.0, 0]], directions=[[0, -1.0, 0]],
                                   dtype=dtype, device=cd)
    y = np.sqrt(0.8**2 - 0.45**2)
    np.testing.assert_allclose(lst.t_hit, [5.0 - y, 5.0 + y], rtol=2e-6)


def spindle_axis_rays(big, small, dtype):
    """Rays parallel to the y axis at distances 0 and 1e-12·R .. 0.3·R from it, from both
    sides, at three azimuths, starting 5r from the ring's plane; their distances b."""
    b = np.concatenate([[0.0], np.geomspace(1e-12, 0.3, 60)]) * big
    rows = []
    for azimuth in (0.0, 0.7, 2.5):
        for sign in (1.0, -1.0):
            o = np.stack([b * np.cos(azimuth), np.full_like(b, -5.0 * small * sign),
                          b * np.sin(azimuth)], 1)
            rows.append((o, np.broadcast_to([0.0, sign, 0.0], o.shape)))
    o = np.concatenate([r[0] for r in rows]).astype(dtype)
    d = np.concatenate([r[1] for r in rows]).astype(dtype)
    return o, d, np.hypot(o[:, 0].astype(float), o[:, 2].astype(float))


def check_spindle_axis_rays(big, small, dtype, cd):
    scene = pyrt.Scene()
    scene.add_torus(big, small)
    o, d, b = spindle_axis_rays(big, small, dtype)
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    count = scene.count_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    np.testing.assert_array_equal(count, 2)
    want = 5.0 * small - np.sqrt(small**2 - (big - b) ** 2)
    tol = 2e-6 if dtype == np.float32 else 1e-14
    np.testing.assert_allclose(hits.t_hit, want, rtol=tol)


@pytest.mark.parametrize("big, small", [(0.5, 0.8), (5e3, 8e3)],
                         ids=["R=0.5,r=0.8", "R=5e3,r=8e3"])
def test_rays_along_and_near_a_spindle_axis_meet_the_cusps(big, small, spindle_dtype, cd):
    """A spindle torus's axis meets its surface only at the two cusps y = ±√(r² − R²), where
    the apple g = 0 and the lemon h = 0 touch; a ray parallel to the axis at a distance b
    meets g at y = ±√(r² − (R − b)²) and h (not part of the surface) a little inside. That
    pair is a near-double root of the quartic: before the cusp handling (torus_cusp_pair)
    every ray within 2e-3·R of the axis missed in float32 and within 1e-6·R in float64, and
    the exact axis missed in both. Closed form: 2 crossings, the first at t = 5r − y."""
    check_spindle_axis_rays(big, small, spindle_dtype[0], cd)


def test_near_horn_spindle_axis_in_float64(cd):
    """R = 1, r = 1.001: the cusps sit at y = ±0.045, close to the centre, and float64 missed
    the rays 3e-7..2e-6·R off the axis until its cusp band was widened to 1e-4. (The float32
    kernels cannot do this torus: seen from the bounding sphere's entry its four roots along
    the axis cluster within 4 % of their distance, the depressed quartic's constant term
    (2.5e-7) is below its rounding, and the quartic solve returns no usable root; float32
    queries of it run the float64 kernels where the device has fp64, checked here too.)"""
    if not cd.has_fp64:
        pytest.skip(f"{cd.name} has no cl_khr_fp64")
    check_spindle_axis_rays(1.0, 1.001, np.float64, cd)
    check_spindle_axis_rays(1.0, 1.001, np.float32, cd)


def test_oblique_rays_through_a_spindle_cusp_match_a_dense_sign_scan(spindle_dtype, cd):
    """Rays from all around aimed within 1e-9..1e-3·R of a spindle torus's cusps: every
    crossing against an independent scan, the sign changes of g along the ray on a grid of
    1e-5 steps (float64). pyrt.reference misses the cusp crossing on many of these (it reports
    the exit), so it is not the judge here. Rays with two crossings closer than the
    precision's tangency scale (3e-3 float32, 1e-4 float64) in either list are near-tangent
    and left out. Measured on 300 such rays: before torus_cusp_pair 57 of 282 (float64) and
    120 of 275 (float32) had a wrong count; now float64 none, and the float32 kernels, whose
    resolution of the cusp (a singular point) is coarser, a known few (3 of 275; asked: at
    most 4 %); float32 queries, which run the float64 kernels on a device with fp64, none."""
    dtype, float32_kernels = spindle_dtype
    big, small = 0.5, 0.8
    scene = pyrt.Scene()
    scene.add_torus(big, small)
    rng = np.random.default_rng(11)
    n = 120
    cusp_y = np.sqrt(small**2 - big**2)
    u = rng.normal(size=(n, 3))
    o = u / np.linalg.norm(u, axis=1)[:, None] * 3 * (big + small)
    target = np.zeros((n, 3))
    target[:, 1] = np.where(rng.random(n) < 0.5, cusp_y, -cusp_y)
    target += rng.normal(size=(n, 3)) * (10.0 ** rng.uniform(-9, -3, n))[:, None] * big
    d = target - o
    d /= np.linalg.norm(d, axis=1)[:, None]
    o, d = o.astype(dtype), d.astype(dtype)
    lst = scene.list_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    step = 1e-5
    close = 3e-3 if dtype == np.float32 else 1e-4
    # the grid's resolution; float32 near the cusp within 1e-4 (3e-5 of t)
    tol = 1e-4 if dtype == np.float32 else 2 * step
    ts = np.arange(0.0, 2 * 3 * (big + small), step)
    checked = wrong = 0
    for i in range(n):
        p = o[i].astype(float) + ts[:, None] * d[i].astype(float)
        g = (np.hypot(p[:, 0], p[:, 2]) - big) ** 2 + p[:, 1] ** 2 - small**2
        want = ts[np.flatnonzero(np.sign(g[1:]) != np.sign(g[:-1]))]
        got = np.sort(lst.t_hit[lst.ray_splits[i]:lst.ray_splits[i + 1]])
        if any(len(x) > 1 and np.diff(x).min() < close for x in (want, got)):
            continue
        checked += 1
        if len(got) != len(want):
            wrong += 1
            continue
        np.testing.assert_allclose(got, want, atol=tol)
        assert hits.hit[i] == (len(want) > 0)
        if len(want):
            assert abs(hits.t_hit[i] - want[0]) < tol
    assert checked > 0.8 * n, checked
    assert wrong <= (0.04 * checked if float32_kernels else 0), (wrong, checked)


# Rays near the axis of near-horn, horn and spindle tori on which the float32 kernels fail
# (seeded sweeps of session 20: origins inside the tube, rays through the cusps, rays along the
# axis past a horn torus's centre): (R, r/R, transformed, origin, direction), float32 values.
# The float32 quartic loses a pair of crossings, a single one, or the whole torus there.
NEAR_AXIS_XF = pm.povray_scale([1.0, 2.0, 0.5]) @ pm.povray_rotate([30, 40, 10])
NEAR_AXIS_RAYS = [
    (0.001, 1.0, False, [5.592903562501306e-06, -0.00010921162902377546, -1.9890276234946214e-05],
     [0.13074828684329987, -0.9221577048301697, 0.36404675245285034]),
    (0.001, 1.5, False, [0.0005866987630724907, 0.0012590696569532156, 0.0005135821411386132],
     [-0.7602322101593018, -0.15601366758346558, -0.630639910697937]),
    (0.001, 3.0, True, [-0.005749986041337252, -0.10623308271169662, 0.02726501040160656],
     [0.0052796523086726665, 0.10109224915504456, -0.02780703641474247]),
    (1.0, 1.0, False, [-0.4605149030685425, 0.05012969672679901, -0.7984877824783325],
     [0.5022255778312683, 0.03046087734401226, 0.8641999959945679]),
    (1.0, 1.0, True, [-7.030497074127197, -72.31552124023438, -7.801478862762451],
     [0.17579512298107147, 1.8078538179397583, 0.19505025446414948]),
    (0.001, 0.99, False, [1.568129300721921e-05, 7.325811566261109e-06, 0.00019145896658301353],
     [-0.15898431837558746, 0.6416449546813965, -0.7503437399864197]),
    (1.0, 0.999, True, [-6.618423938751221, -72.74414825439453, -7.610518932342529],
     [0.1654711365699768, 1.819538950920105, 0.1903587281703949]),
    (0.001, 1.01, False, [0.00033322061062790453, 0.012614104896783829, 0.0006547566736117005],
     [-0.00033147839712910354, -0.012415171600878239, -0.0006539891473948956]),
    (1.0, 1.1, False, [34.35875701904297, -80.00193786621094, -15.07172679901123],
     [-34.35804748535156, 79.5391616821289, 15.07048511505127]),
    (1.0, 1.1, True, [-0.04507661610841751, -0.8119421601295471, -0.09073197841644287],
     [-0.8086860775947571, -1.1503969430923462, 0.061590563505887985]),
    (10000.0, 1.0, False, [-1386.864501953125, -400000.0, -706.1344604492188],
     [0.0034430809319019318, 1.0, 0.0017812848091125488]),
    (10000.0, 1.01, True, [-65631.8515625, -697189.375, -66408.0078125],
     [65454.73828125, 695261.125, 66197.5859375]),
    (10000.0, 0.999, True, [2533.36279296875, 4549.83056640625, 233.39869689941406],
     [-0.6564083695411682, -1.4627044200897217, -0.09253642708063126]),
]


def near_axis_answers(cd):
    """For each NEAR_AXIS_RAYS ray: (float32 list_intersections t, cast_rays t, the
    reference's crossings after the origin)."""
    out = []
    for big, ratio, xf, o, d in NEAR_AXIS_RAYS:
        scene = pyrt.Scene()
        scene.add_torus(big, big * ratio, transform=NEAR_AXIS_XF if xf else None)
        o32, d32 = np.array([o], np.float32), np.array([d], np.float32)
        lst = scene.list_intersections(origins=o32, directions=d32, device=cd)
        hit = scene.cast_rays(origins=o32, directions=d32, device=cd)
        want = np.sort(ref.crossings(scene.objects, o32.astype(float), d32.astype(float)).t)
        out.append((np.sort(lst.t_hit.astype(float)), float(hit.t_hit[0]), want[want > 0]))
    return out


def test_float32_queries_of_near_horn_and_spindle_tori_are_right_near_the_axis(cd):
    """A float32 query of a torus with r >= 0.95 R runs the float64 kernels on a device with
    fp64 (precision.kernel_precision) and rounds the answers: every crossing of the hard rays
    as the reference has them, where the float32 kernels (what a device without fp64 runs)
    miss some on most of them."""
    if not cd.has_fp64:
        pytest.skip(f"{cd.name} has no cl_khr_fp64: float32 queries stay in float32")
    for got, first, want in near_axis_answers(cd):
        assert len(got) == len(want), (got, want)
        np.testing.assert_allclose(got, want, rtol=1e-6)
        assert first == pytest.approx(want[0], rel=1e-6)


def test_the_float32_kernels_do_fail_on_the_near_axis_rays(cd, monkeypatch):
    """What the promotion above is for: with it switched off (as on a device without fp64),
    the float32 kernels get the crossings of at least 8 of the 13 rays wrong (measured: 13)."""
    monkeypatch.setattr(precision, "FLOAT32_TORUS_RATIO", np.inf)
    wrong = sum(len(got) != len(want) or not np.allclose(got, want, rtol=1e-5)
                for got, _, want in near_axis_answers(cd))
    assert wrong >= 8, wrong


def test_promotion_to_float64_keeps_the_asked_dtype_and_ring_tori_in_float32(cd):
    """The promoted query's outputs are float32 and equal to the float64 query's rounded; a
    ring torus (r < 0.95 R) is not promoted (its answers differ from float64's in the last
    bits)."""
    if not cd.has_fp64:
        pytest.skip(f"{cd.name} has no cl_khr_fp64")
    rng = np.random.default_rng(3)
    o = rng.normal(size=(500, 3)) * 0.3 + [0, 0, -4]
    d = rng.normal(size=(500, 3)) * 0.2 + [0, 0, 1]
    for ratio, promoted in ((1.2, True), (0.9, False)):
        scene = pyrt.Scene()
        scene.add_torus(1.0, ratio)
        h32 = scene.cast_rays(origins=o.astype(np.float32), directions=d.astype(np.float32),
                              device=cd)
        h64 = scene.cast_rays(origins=o.astype(np.float32), directions=d.astype(np.float32),
                              dtype=np.float64, device=cd)
        assert h32.t_hit.dtype == h32.primitive_normals.dtype == np.float32
        assert h32.hit.any()
        same = np.array_equal(h32.t_hit, h64.t_hit.astype(np.float32)) and np.array_equal(
            h32.primitive_normals, h64.primitive_normals.astype(np.float32))
        assert same == promoted, ratio
        lst = scene.list_intersections(origins=o, directions=d, device=cd)
        assert lst.t_hit.dtype == lst.primitive_normals.dtype == np.float32
        bare = scene.cast_rays(origins=o, directions=d, surface=False, device=cd)
        np.testing.assert_array_equal(bare.t_hit, h32.t_hit)  # float32 too


def test_a_promoted_query_keeps_float32s_window_and_range(cd):
    """Crossings beyond the float32 range (|d| = 1e-38: t = 3.7e38) are misses of a float32
    query, promoted or not (they would round to inf while counted as hits); windows hold as
    asked."""
    if not cd.has_fp64:
        pytest.skip(f"{cd.name} has no cl_khr_fp64")
    scene = pyrt.Scene()
    scene.add_torus(0.5, 0.8)  # spindle: promoted; crossings at x = -1.3 and 1.3
    o = np.array([[-5.0, 0, 0]] * 3)
    d = np.array([[1e-38, 0, 0], [1.0, 0, 0], [1.0, 0, 0]])
    tmin = np.array([0.0, 4.0, 0.0])
    tmax = np.array([np.inf, np.inf, 5.0])
    hits = scene.cast_rays(origins=o, directions=d, tmin=tmin, tmax=tmax, device=cd)
    np.testing.assert_array_equal(hits.geometry_ids, [-1, 0, 0])
    assert hits.t_hit[1] == np.float32(6.3) and hits.t_hit[2] == np.float32(3.7)
    counts = scene.count_intersections(origins=o, directions=d, tmin=tmin, tmax=tmax, device=cd)
    np.testing.assert_array_equal(counts, [0, 1, 1])


def test_errata_5_2_5_non_unit_direction_and_povray_axis(dtype, cd):
    """G = ‖D‖², not 1 (ERRATA 5.2.5): the same ray with d scaled by 3 gives t / 3. The ring
    lies in the x–z plane around y, and the normal is P − Q (Q on the ring)."""
    scene = pyrt.Scene()
    scene.add_torus(2.0, 0.5)
    o = np.array([[0.0, 0.0, -6.0], [0.0, 0.0, -6.0], [0.0, 6.0, 2.0]])
    d = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 3.0], [0.0, -1.0, 0.0]])
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    np.testing.assert_allclose(hits.t_hit, [3.5, 3.5 / 3, 5.5], rtol=1e-6)
    np.testing.assert_allclose(hits.primitive_normals, [[0, 0, -1], [0, 0, -1], [0, 1, 0]],
                               atol=1e-6)


def test_errata_5_2_6_torus_off_the_origin_by_transform(dtype, cd):
    """Notes 5.2.6 expand a moved torus by hand (with sign errors); pyrt moves the ray into the
    torus frame instead. A torus rotated upright and moved to (3, 1, 2) is hit where the
    analytic picture says."""
    m = pm.povray_transform([{"rotate": [90, 0, 0]}, {"translate": [3, 1, 2]}])
    scene = pyrt.Scene()
    scene.add_torus(1.0, 0.2, transform=m)  # now a vertical ring in the x–y plane at z = 2
    o = np.array([[3.0, 1.0, -5.0], [3.0 + 1.0, 1.0, -5.0], [-5.0, 1.0, 2.0]])
    d = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    assert not hits.hit[0]  # through the hole
    np.testing.assert_allclose(hits.t_hit[1:], [7.0 - 0.2, 8.0 - 1.2], rtol=1e-6)


@pytest.mark.parametrize("major, minor, bad", [(0, 0.1, "major_radius"),
                                               (-1, 0.1, "major_radius"),
                                               (1, 0, "minor_radius"),
                                               (float("nan"), 0.1, "major_radius"),
                                               (1, float("inf"), "minor_radius")])
def test_invalid_radii_raise_value_error_naming_the_argument(major, minor, bad):
    with pytest.raises(ValueError, match=bad):
        pyrt.Scene().add_torus(major, minor)


def test_graze_before_a_short_chord_thin_torus(dtype, cd):
    """Met while testing: R = 1e-3, r = 1e-5, a far ray that first passes within rounding of
    the tube (a float32 near-tangency) and then cuts a short chord at t ≈ 1.00072. float64
    must find exactly the chord; float32 may also report the graze, but then as a pair of
    crossings close together just before it."""
    scene = pyrt.Scene()
    scene.add_torus(1e-3, 1e-5)
    o = np.array([[0.032221053, -0.0009392723, -0.3255451]], np.float32).astype(dtype)
    d = np.array([[-0.032917496, 0.00093289994, 0.3259917]], np.float32).astype(dtype)
    lst = scene.list_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    t_ref = np.sort(ref.crossings(scene.objects, o, d).t)
    np.testing.assert_allclose(t_ref, [1.00072171, 1.00078775], rtol=1e-7)
    if dtype == np.float64:
        np.testing.assert_allclose(lst.t_hit, t_ref, rtol=1e-13)
    else:
        np.testing.assert_allclose(lst.t_hit[-2:], t_ref, rtol=1e-6)
        assert len(lst.t_hit) in (2, 4)
        if len(lst.t_hit) == 4:
            assert abs(lst.t_hit[1] - lst.t_hit[0]) < 1e-5


def test_uv_follows_the_documented_parametrisation(dtype, cd):
    """u: turn around y from +z toward +x; v: turn around the tube from the outer equator
    toward +y (each in [0, 1))."""
    scene = pyrt.Scene()
    scene.add_torus(1.0, 0.25)
    o = np.array([[0, 0, -5.0], [1.0, 5.0, 0], [5.0, 0, 0]])
    d = np.array([[0, 0, 1.0], [0, -1.0, 0], [-1.0, 0, 0]])
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    # outer equator at −z; top of the tube at +x; outer equator at +x
    np.testing.assert_allclose(hits.primitive_uvs, [[0.5, 0.0], [0.25, 0.25], [0.25, 0.0]],
                               atol=1e-6)
