"""``pyrt render``: outputs by extension with POV-Ray's encodings, AOV channels, atomic writes,
and the command line's messages and exit codes."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pyrt import imageio
from pyrt.cli import main
from pyrt.imageio import read_image, write_image

ROOT = Path(__file__).resolve().parent.parent
SHOWCASE = ROOT / "examples" / "showcase.toml"
BG = [0.25, 0.5, 0.75]


def flat(h=3, w=4, colour=BG):
    return np.broadcast_to(np.asarray(colour, np.float32), (h, w, 3)).copy()


def test_png16_uses_povrays_srgb_encoding(tmp_path):
    # povray-semantics §5: background <0.25, 0.5, 0.75>, default File_Gamma, +FN16
    write_image(tmp_path / "a.png", flat(), bits=16)
    pixels, names = read_image(tmp_path / "a.png")
    assert pixels.dtype == np.uint16 and names == ["R", "G", "B"]
    np.testing.assert_array_equal(pixels[0, 0], [35199, 48192, 57725])


@pytest.mark.povray
@pytest.mark.skipif(shutil.which("povray") is None, reason="make test installs povray")
def test_png8_matches_povrays_own_file(tmp_path):
    colours = [[0.001, 0.02, 0.2], [0.5, 0.9, 1.7]]  # below the sRGB knee, mid, clipped
    ini = tmp_path / "batch.ini"
    ini.write_text("Display=off\nAntialias=off\nVerbose=off\nPause_When_Done=off\n")
    for k, c in enumerate(colours):
        pov = tmp_path / f"bg{k}.pov"
        pov.write_text("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"
                       f"background {{ rgb <{c[0]}, {c[1]}, {c[2]}> }}\n")
        subprocess.run(["povray", f"+I{pov}", f"+O{tmp_path / f'pov{k}.png'}", "+W4", "+H3",
                        "-D", "-A", "+FN8", "-GS", "-GR"], env={**os.environ, "HOME": str(
                            tmp_path), "POVINI": str(ini)}, capture_output=True, check=True,
                       timeout=60)
        want, _ = read_image(tmp_path / f"pov{k}.png")
        write_image(tmp_path / f"ours{k}.png", flat(colour=c))
        got, _ = read_image(tmp_path / f"ours{k}.png")
        np.testing.assert_array_equal(got, want[..., :3])


def test_exr_and_npz_hold_beauty_alpha_and_aovs(tmp_path):
    h, w = 3, 4
    aovs = {"distance": np.full((h, w), np.inf, np.float32),
            "normal": np.zeros((h, w, 3), np.float32),
            "geometry_id": np.arange(h * w, dtype=np.int32).reshape(h, w) - 1,
            "primitive_id": np.full((h, w), 7, np.int32)}
    aovs["distance"][1, 2] = 3.5
    aovs["normal"][..., 1] = 1
    alpha = np.ones((h, w), np.float32)
    write_image(tmp_path / "a.exr", flat(), alpha, aovs)
    pixels, names = read_image(tmp_path / "a.exr")
    ch = {n: pixels[..., k] for k, n in enumerate(names)}
    assert set(names) == {"R", "G", "B", "A", "distance", "normal.X", "normal.Y", "normal.Z",
                          "geometry_id", "primitive_id"}
    np.testing.assert_array_equal(ch["G"], 0.5)  # linear, not encoded
    np.testing.assert_array_equal(ch["distance"], aovs["distance"])
    np.testing.assert_array_equal(ch["geometry_id"], aovs["geometry_id"])
    np.testing.assert_array_equal(ch["normal.Y"], 1)
    write_image(tmp_path / "a.npz", flat(), alpha, aovs)
    with np.load(tmp_path / "a.npz") as z:
        assert set(z.files) == {"beauty", "alpha", *aovs}
        assert z["beauty"].dtype == np.float32 and z["geometry_id"].dtype == np.int32
        np.testing.assert_array_equal(z["geometry_id"], aovs["geometry_id"])


def test_tiff_is_written_like_png(tmp_path):
    write_image(tmp_path / "a.tif", flat(), bits=16)
    pixels, _ = read_image(tmp_path / "a.tif")
    np.testing.assert_array_equal(pixels[0, 0], [35199, 48192, 57725])


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    out = tmp_path / "keep.png"
    out.write_bytes(b"old")

    def interrupted(*args):
        Path(args[0]).write_bytes(b"partial")
        raise KeyboardInterrupt

    monkeypatch.setattr(imageio, "_write_oiio", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_image(out, flat())
    assert out.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.png"]


def cli(capsys, *args):
    code = main(["render", *map(str, args)])
    return code, capsys.readouterr().err


def test_cli_renders_and_summarises(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, err = cli(capsys, SHOWCASE, "-W", 40, "-H", 30)
    assert code == 0 and (tmp_path / "showcase.png").is_file()
    assert "40x30" in err and "Mrays/s" in err
    code, err = cli(capsys, SHOWCASE, "-W", 40, "-H", 30, "--quiet", "-o", "x.npz", "--aov",
                    "distance,geometry_id", "--dtype", "float64")
    assert code == 0 and err == ""
    with np.load(tmp_path / "x.npz") as z:
        assert set(z.files) == {"beauty", "alpha", "distance", "geometry_id"}
        assert z["beauty"].shape == (30, 40, 3)


@pytest.mark.parametrize(("args", "message"), [
    (["missing.toml"], "missing.toml: no such file"),
    ([SHOWCASE, "-o", "x.jpg"], "unknown extension '.jpg'"),
    ([SHOWCASE, "-o", "/nonexistent-folder/x.png"], "does not exist"),
    ([SHOWCASE, "--aov", "depth", "-o", "x.exr"], "unknown AOV 'depth'"),
    ([SHOWCASE, "--aov", "distance", "-o", "x.png"], "need an .exr or .npz"),
    ([SHOWCASE, "-W", "0"], "--width must be between 1 and 65536"),
    (["bad.toml"], "bad.toml: object 1 ('ball'): radius: expected a number, got a string"),
])
def test_cli_errors_are_one_line_with_status_2(args, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.toml").write_text('[[object]]\ntype = "plane"\nnormal = [0, 1, 0]\n'
                                       'distance = 0\n[[object]]\ntype = "sphere"\n'
                                       'name = "ball"\ncenter = [0, 0, 0]\nradius = "1"\n')
    code, err = cli(capsys, *args)
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_cli_unwritable_folder(tmp_path, capsys, monkeypatch):
    (tmp_path / "ro").mkdir(mode=0o500)
    if os.geteuid() == 0:  # root writes anywhere: let the check see what a user would
        monkeypatch.setattr(os, "access", lambda *a, **k: False)
    code, err = cli(capsys, SHOWCASE, "-o", tmp_path / "ro" / "x.png")
    assert code == 2 and "not writable" in err


needs_povray = pytest.mark.skipif(shutil.which("povray") is None,
                                  reason="make test installs povray")


@pytest.mark.povray
@needs_povray
def test_cli_povray_backend_writes_the_same_formats(tmp_path, capsys):
    code, err = cli(capsys, SHOWCASE, "--backend", "povray", "-W", 40, "-H", 30, "-o",
                    tmp_path / "p.npz", "--aov", "distance,normal,geometry_id", "--keep-pov",
                    tmp_path / "kept")
    assert code == 0, err
    assert "(povray)" in err
    with np.load(tmp_path / "p.npz") as z:
        assert set(z.files) == {"beauty", "alpha", "distance", "normal", "geometry_id"}
        assert z["beauty"].shape == (30, 40, 3) and z["geometry_id"].dtype == np.int32
    kept = sorted(p.name for p in (tmp_path / "kept").iterdir())
    assert {"beauty.pov", "id.pov", "distance.pov", "normal.pov", "beauty.png"} <= set(kept)
    code, err = cli(capsys, SHOWCASE, "--backend", "povray", "--aov", "primitive_id", "-o",
                    tmp_path / "q.exr")
    assert code == 2 and "no primitive_id" in err


def test_cli_povray_missing_names_the_package(tmp_path, capsys, monkeypatch):
    import pyrt.povray_backend as pb

    monkeypatch.setattr(pb.shutil, "which", lambda name: None)
    code, err = cli(capsys, SHOWCASE, "--backend", "povray", "-o", tmp_path / "x.png")
    assert code == 1 and "apt-get install povray" in err and "make test" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.povray
@needs_povray
def test_povray_failure_and_timeout_are_reported(tmp_path, monkeypatch):
    import povexport
    from pyrt.povray_backend import PovrayError, render_povray
    from pyrt.scenefile import load_scene

    desc = load_scene(SHOWCASE)
    with pytest.raises(PovrayError, match="within 0.001 s"):
        render_povray(desc, 64, 48, timeout=0.001)
    monkeypatch.setattr(povexport, "to_pov", lambda *a, **k: "#version 3.7;\nsphere { <0,0,0>\n")
    with pytest.raises(PovrayError, match=r"(?s)beauty\.pov.*Line: 2.*Parse Error"):
        render_povray(desc, 8, 6)


def test_cli_export_writes_pov(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["export", str(SHOWCASE), "-W", "64", "-H", "48"]) == 0
    text = (tmp_path / "showcase.pov").read_text()
    assert text.startswith("// povexport") and "#version 3.7;" in text
    assert main(["export", str(SHOWCASE), "-o", "x.png"]) == 2
    assert "expected a .pov file" in capsys.readouterr().err


@pytest.mark.povray
@needs_povray
def test_cli_compare_reports_and_gates(tmp_path, capsys):
    import json

    code = main(["compare", str(SHOWCASE), "-W", "48", "-H", "36", "--json", "--diff",
                 str(tmp_path / "d.png")])
    out = capsys.readouterr().out
    assert code == 0
    report = json.loads(out)
    assert report["geometry_id"]["agreement"] > 0.999
    assert set(report) >= {"distance_rel_error", "normal_angle_rad", "beauty", "seconds"}
    assert (tmp_path / "d.png").is_file()
    code = main(["compare", str(SHOWCASE), "-W", "48", "-H", "36", "--min-psnr", "1000"])
    captured = capsys.readouterr()
    assert code == 1 and "FAILED --min-psnr" in captured.out


def test_ctrl_c_leaves_no_file_and_no_temporary(tmp_path):
    """A real SIGINT to a real process in the middle of a long render (6144 x 6144: on the
    Zen 5 host a 4096 x 4096 one, process start included, ended 2.6-2.8 s after its start, so
    the signal at 2.5 s sometimes came too late)."""
    proc = subprocess.Popen([sys.executable, "-m", "pyrt", "render", str(SHOWCASE), "-W",
                             "6144", "-H", "6144", "-o", "big.png"], cwd=tmp_path,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(2.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_encoded_pixels_match_the_whole_image_encoding(rng):
    """Band-by-band encoding (imageio.encoded_pixels) gives the codes of the whole-image
    formula, with values outside [0, 1] and an odd size."""
    from pyrt.imageio import encoded_pixels, quantize, srgb_encode

    beauty = (rng.random((131, 77, 3)) * 1.4 - 0.2).astype(np.float32)
    alpha = rng.random((131, 77)).astype(np.float32)
    for bits in (8, 16):
        want = np.dstack([quantize(srgb_encode(beauty), bits), quantize(alpha, bits)])
        np.testing.assert_array_equal(encoded_pixels(beauty, alpha, bits), want)
        np.testing.assert_array_equal(encoded_pixels(beauty, None, bits), want[..., :3])
