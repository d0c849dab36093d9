"""Kernel sources: found, assembled with #line markers, built warning-free in both
precisions, cached in memory and on disk, and build failures reported in full."""

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pyopencl as cl
import pytest

import pyrt
from pyrt import kernel_source, programs

CHECKOUT_KERNELS = Path(__file__).resolve().parent.parent / "kernels"


def test_every_family_builds_without_warnings_in_both_precisions(cd, dtype):
    precision = np.dtype(dtype).name
    names: set[str] = set()
    for family in kernel_source.families():
        src = kernel_source.assemble(family)
        opts = [*kernel_source.build_options(precision), "-Werror"]
        prg = cl.Program(cd.context, src).build(options=opts, devices=[cd.device])
        log = prg.get_build_info(cd.device, cl.program_build_info.LOG).strip()
        assert "warning" not in log.lower(), log
        names.update(filter(None, prg.kernel_names.split(";")))
    assert {"transform_apply", "scene_closest_hit", "scene_any_hit", "scene_count",
            "scene_list"} <= names


def test_geometry_code_names_no_bare_float_or_double():
    import re

    for path in CHECKOUT_KERNELS.rglob("*"):
        if path.suffix not in (".cl", ".h") or path.name == "real.h":
            continue
        code = re.sub(r"/\*.*?\*/|//[^\n]*", "", path.read_text(), flags=re.S)
        assert not re.search(r"\b(float|double)[234]?\b", code), path


def test_assembled_source_inlines_headers_once_with_line_markers():
    src = kernel_source.assemble("transform")
    assert src.count("#define PYRT_REAL_H") == 1
    assert '#line 1 "common/real.h"' in src
    assert '#line 1 "transform.cl"' in src
    assert "#include" not in src


def test_an_edited_kernel_file_is_picked_up(monkeypatch, tmp_path):
    """assemble() remembers program texts; a kernel file changed on disk (kernel development)
    is seen once the folder is looked at again (at most SIGNATURE_SECONDS later)."""
    shutil.copytree(CHECKOUT_KERNELS, tmp_path / "kernels")
    monkeypatch.setenv("PYRT_KERNEL_DIR", str(tmp_path / "kernels"))
    before = kernel_source.assemble("transform")
    assert kernel_source.assemble("transform") is before  # remembered, not re-read
    path = tmp_path / "kernels" / "transform.cl"
    path.write_text(path.read_text() + "\n/* edited */\n")
    monkeypatch.setattr(kernel_source, "SIGNATURE_SECONDS", 0.0)
    after = kernel_source.assemble("transform")
    assert "/* edited */" in after and "/* edited */" not in before
    assert kernel_source.source_digest(after) != kernel_source.source_digest(before)


def test_kernel_dir_precedence_and_error(monkeypatch, tmp_path):
    monkeypatch.setenv("PYRT_KERNEL_DIR", str(tmp_path / "nowhere"))
    assert Path(str(kernel_source.kernel_dir())) == CHECKOUT_KERNELS.resolve() or \
        "site-packages" in str(kernel_source.kernel_dir())
    monkeypatch.setattr(kernel_source, "candidate_dirs",
                        lambda: [("PYRT_KERNEL_DIR", tmp_path / "nowhere")])
    with pytest.raises(FileNotFoundError, match="looked in PYRT_KERNEL_DIR.*Set PYRT_KERNEL_DIR"):
        kernel_source.kernel_dir()


def test_build_options_are_value_safe():
    for precision in kernel_source.PRECISIONS:
        opts = " ".join(kernel_source.build_options(precision))
        assert "fast-relaxed" not in opts and "mad-enable" not in opts and "unsafe" not in opts
    with pytest.raises(ValueError, match="precision must be one of"):
        kernel_source.build_options("float16")


def test_program_cache_returns_the_same_program(cd):
    a = programs.get_program(cd, "transform", "float32")
    b = programs.get_program(cd, "transform", "float32")
    assert a is b
    assert a.kernel("transform_apply") is b.kernel("transform_apply")
    if cd.has_fp64:
        assert programs.get_program(cd, "transform", "float64") is not a


def test_build_failure_reports_family_precision_options_and_log(cd, monkeypatch, tmp_path):
    (tmp_path / "common").mkdir()
    for header in (CHECKOUT_KERNELS / "common").iterdir():
        (tmp_path / "common" / header.name).write_text(header.read_text())
    (tmp_path / "broken.cl").write_text(textwrap.dedent("""\
        #include "common/real.h"
        __kernel void broken_k(__global real *a) { a[0] = undefined_symbol; }
        """))
    monkeypatch.setenv("PYRT_KERNEL_DIR", str(tmp_path))
    with pytest.raises(pyrt.KernelBuildError) as info:
        programs.get_program(cd, "broken", "float32")
    err = info.value
    assert err.family == "broken" and err.precision == "float32"
    assert "PYRT_REAL_DOUBLE=0" in " ".join(err.options)
    assert "undefined_symbol" in err.log
    assert "broken.cl" in err.log  # the #line markers name the family file


def test_disk_cache_works_without_home_under_pyrt_cache_dir(tmp_path):
    cache = tmp_path / "cache"
    env = {k: v for k, v in os.environ.items() if k not in ("HOME", "POCL_CACHE_DIR")}
    env["PYRT_CACHE_DIR"] = str(cache)
    code = ("import numpy as np, pyrt; "
            "r = pyrt.transform_points_cl(np.eye(4), [[1.0, 2.0, 3.0]]); "
            "assert r.tolist() == [[1.0, 2.0, 3.0]]; "
            "print(pyrt.get_device().device.platform.name)")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout
    if "Portable Computing Language" in out:
        cached = list((cache / "pocl").rglob("*"))
        assert any(p.is_file() for p in cached), "PoCL wrote nothing under PYRT_CACHE_DIR"
