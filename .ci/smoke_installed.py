"""Smoke test of an installed wheel, run from outside the checkout: the package is the
installed one, its kernels are the checkout's kernels exactly (nothing missing, nothing
stray), and a kernel builds and runs correctly."""

import sys
import zipfile
from pathlib import Path

import numpy as np

import pyrt
from pyrt import kernel_source

checkout_kernels, wheel = Path(sys.argv[1]), sys.argv[2]
assert "site-packages" in pyrt.__file__, f"pyrt imported from {pyrt.__file__}, not the install"
kdir = Path(str(kernel_source.kernel_dir()))
assert "site-packages" in str(kdir), f"kernels found at {kdir}, not in the installed package"

want = sorted(str(p.relative_to(checkout_kernels)) for p in checkout_kernels.rglob("*")
              if p.is_file())
with zipfile.ZipFile(wheel) as zf:
    shipped = sorted(n[len("pyrt/kernels/"):] for n in zf.namelist()
                     if n.startswith("pyrt/kernels/") and not n.endswith("/"))
assert shipped == want, f"wheel kernels {shipped} != checkout kernels {want}"

m = pyrt.math.povray_transform([{"rotate": [0, 90, 0]}, {"translate": [1, 2, 3]}])
got = pyrt.transform_points_cl(m, [[1.0, 0.0, 0.0]])
np.testing.assert_allclose(got, [[1.0, 2.0, 2.0]], atol=1e-6)
print(f"pyrt {pyrt.__version__} from {pyrt.__file__}: {len(shipped)} kernel files, "
      f"transform kernel OK on {pyrt.get_device().name}")

# the renderer and the exporter, as installed: a scene file in, an image and a .pov out
import subprocess  # noqa: E402
import tempfile  # noqa: E402

import povexport  # noqa: E402
from pyrt.imageio import read_image  # noqa: E402

with tempfile.TemporaryDirectory() as tmp:
    scene = Path(tmp) / "s.toml"
    scene.write_text('[camera]\nlocation = [0, 0, -4]\nlook_at = [0, 0, 0]\nangle = 40\n'
                     '[render]\nwidth = 32\nheight = 24\n[[light]]\nlocation = [3, 3, -3]\n'
                     '[[object]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 1\n'
                     'color = [1, 0, 0]\n')
    subprocess.run([sys.executable, "-m", "pyrt", "render", str(scene), "-o",
                    str(Path(tmp) / "s.png"), "--quiet"], check=True)
    pixels, _ = read_image(Path(tmp) / "s.png")
    assert pixels.shape == (24, 32, 3) and pixels[12, 16, 0] > pixels[12, 16, 1]
    assert "sphere {" in povexport.to_pov(pyrt.load_scene(scene), 32, 24)
print("pyrt render and povexport OK from the installed wheel")
