#!/bin/bash
# Here, before a session's first call of the device tool: the wheels benchmarks/device_run.sh
# installs there (its image has Python 3.12 and numpy but no pyopencl), downloaded into .whl,
# which .git/info/exclude keeps out of git; the call names .whl in `carry`. About 60 MB, the
# PoCL CPU driver (the reference) 58 MB of it: under the 64 MiB a call carries.
set -eu
cd "$(dirname "$0")/.."
grep -qx '/.whl/' .git/info/exclude 2>/dev/null || echo '/.whl/' >> .git/info/exclude
mkdir -p .whl
python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 \
    --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 \
    --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 -d .whl \
    "pyopencl==2026.1.5" "pocl-binary-distribution==3.0" pytools platformdirs siphash24 tomli \
    trimesh
du -sh .whl
