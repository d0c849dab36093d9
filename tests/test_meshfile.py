"""Mesh files through trimesh: every format it writes reads back to the same hits, a Trimesh
goes straight into add_mesh, bad files give errors that name them, scene files take file =."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import povexport
import pyrt
from pyrt.scenefile import load_scene, parse_scene

trimesh = pytest.importorskip("trimesh", reason="the mesh extra (installed by make test)")
ROOT = Path(__file__).resolve().parent.parent
LUMPY = ROOT / "tests" / "scenes" / "meshes" / "lumpy.obj"


def rays(n=3000, seed=3):
    rng = np.random.default_rng(seed)
    o = rng.normal(size=(n, 3)) * 4
    return o, rng.uniform(-1, 1, (n, 3)) - o


@pytest.mark.parametrize("ext", [".obj", ".ply", ".stl", ".glb", ".off"])
def test_every_format_gives_the_same_hits(ext, tmp_path):
    mesh = trimesh.load(LUMPY, force="mesh", process=False)
    path = tmp_path / f"m{ext}"
    mesh.export(path)
    a, b = pyrt.Scene(), pyrt.Scene()
    a.add_mesh(mesh.vertices, mesh.faces)
    b.add_mesh_file(path)
    o, d = rays()
    ha, hb = a.cast_rays(origins=o, directions=d), b.cast_rays(origins=o, directions=d)
    np.testing.assert_array_equal(ha.hit, hb.hit)
    np.testing.assert_allclose(ha.t_hit[ha.hit], hb.t_hit[hb.hit], rtol=1e-5)
    assert ha.hit.mean() > 0.1


def test_a_trimesh_goes_into_add_mesh():
    mesh = trimesh.creation.icosphere(subdivisions=2)
    scene = pyrt.Scene()
    scene.add_mesh(mesh, transform=pyrt.math.translate([0, 0, 5]))
    h = scene.cast_rays(origins=[0, 0, 0], directions=[0, 0, 1])
    assert h.t_hit[()] == pytest.approx(4.0, abs=2e-2)  # the icosphere's near vertex region
    with pytest.raises(TypeError, match="needs faces"):
        scene.add_mesh(np.zeros((3, 3)))


def test_bad_mesh_files_are_named(tmp_path):
    with pytest.raises(ValueError, match="nope.obj.*does not exist"):
        pyrt.Scene().add_mesh_file(tmp_path / "nope.obj")
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 99\nend_header\n\x00")
    with pytest.raises(ValueError, match="bad.ply"):
        pyrt.Scene().add_mesh_file(bad)
    empty = tmp_path / "empty.obj"
    empty.write_text("v 0 0 0\nv 1 0 0\n")
    with pytest.raises(ValueError, match="empty.obj.*no triangles"):
        pyrt.Scene().add_mesh_file(empty)


def test_scene_files_take_mesh_files_relative_to_themselves(tmp_path):
    desc = load_scene(ROOT / "tests" / "scenes" / "mesh_file.toml")
    scene = desc.build()
    assert scene.objects[1].kind == "mesh" and len(scene.objects[1].params["faces"]) == 320
    assert scene.objects[3].params["instance_of"] == 1  # type = "instance", geometry_id = 1
    assert scene.objects[3].params["faces"] is scene.objects[1].params["faces"]  # no copy
    text = povexport.to_pov(desc, 32, 24)
    assert "mesh2 {" in text and text.count("vertex_vectors { 162,") == 2  # written twice
    assert "lumpy.obj" not in text  # the .pov never reads files
    # round trip keeps the reference, and a missing file is an error naming it and the object
    again = parse_scene(pyrt.scenefile.dumps_scene(desc), path=desc.path)
    assert again.objects[1].params == {"file": "meshes/lumpy.obj"}
    with pytest.raises(pyrt.SceneFileError, match=r"object 0 \('m'\): mesh file .*gone.obj"):
        parse_scene('[[object]]\ntype = "mesh"\nname = "m"\nfile = "gone.obj"\n',
                    path=str(tmp_path / "s.toml"))
