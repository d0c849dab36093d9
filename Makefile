# pyrt: the two commands. `make demo` sets up .venv and renders examples/showcase.toml to
# out/showcase.png with pyrt's OpenCL kernels (the embedded PoCL device unless told
# otherwise); `make test` sets up what the tests need too (POV-Ray included) and runs the whole
# suite. Both are idempotent: the stamps below skip set-up that is already done.

PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python
STAMP_RUN  = $(VENV)/.pyrt-installed
STAMP_TEST = $(VENV)/.pyrt-test-installed
PYTEST_ARGS ?=
# the suite in parallel workers (pytest-xdist, the test extra): on a cold kernel cache it is
# mostly PoCL compiling programs, one core each (2 cores: 428 s against 831 s serial)
PYTEST_WORKERS ?= -n auto --maxprocesses=4

.PHONY: demo test venv opencl povray bench wheel clean

demo: $(STAMP_RUN) opencl
	$(VENV)/bin/pyrt devices
	@mkdir -p out
	$(VENV)/bin/pyrt render examples/showcase.toml -o out/showcase.png

test: $(STAMP_TEST) opencl povray
	$(PY) -m pytest $(PYTEST_WORKERS) $(PYTEST_ARGS)

# The peers in the bench extra: numba, Open3D (open3d-cpu needs Debian's libusb-1.0-0),
# embreex, and Mitsuba 3 (its LLVM backend needs Debian's libllvm19).
bench: $(STAMP_TEST)
	@if ! ldconfig -p 2>/dev/null | grep -q libusb-1.0.so.0 || \
	    ! ls /usr/lib/x86_64-linux-gnu/libLLVM-19.so >/dev/null 2>&1; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libusb-1.0-0 libllvm19; \
	  else \
	    echo "Open3D needs libusb and Mitsuba libllvm19: 'sudo apt-get install libusb-1.0-0 libllvm19' (their benchmark rows are skipped without them)"; \
	  fi; \
	fi
	$(PY) -m pip install -q -e '.[test,bench,mesh]'
	$(PY) -m benchmarks.transform
	$(PY) -m benchmarks.intersect
	$(PY) -m benchmarks.torus
	$(PY) -m benchmarks.accuracy
	$(PY) -m benchmarks.torus_accuracy
	$(PY) -m benchmarks.render
	$(PY) -m benchmarks.mesh
	mkdir -p out && $(PY) -m benchmarks.objects --plot out/objects_scaling.svg
	$(PY) -m benchmarks.latency
	$(PY) -m benchmarks.distance

venv: $(PY)

# A venv needs Debian's python3-venv (ensurepip); install it when root, explain when not.
$(PY):
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 10))' || \
	  { echo "pyrt needs Python 3.10 or newer; $(PYTHON) is $$($(PYTHON) --version 2>&1)"; exit 1; }
	@if ! $(PYTHON) -m venv $(VENV) >/dev/null 2>&1; then \
	  rm -rf $(VENV); \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing python3-venv (Debian package) to create $(VENV)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv \
	      && $(PYTHON) -m venv $(VENV); \
	  else \
	    echo "cannot create $(VENV): install Debian's python3-venv (sudo apt-get install python3-venv)"; \
	    exit 1; \
	  fi; \
	fi
	$(PY) -m pip install -q --upgrade pip

$(STAMP_RUN): pyproject.toml | $(PY)
	$(PY) -m pip install -q -e .
	@touch $@

$(STAMP_TEST): pyproject.toml $(STAMP_RUN)
	$(PY) -m pip install -q -e '.[test]'
	@touch $@

# An OpenCL device whose compiler builds kernels here. The embedded PoCL 3.0 (LLVM 14) rejects
# CPUs newer than its LLVM (AMD Zen 5: "unknown target CPU 'generic'"); Debian's PoCL (LLVM 15)
# knows them, and pyrt then picks it by itself. Installed only where no device compiles.
OPENCL_CHECK = $(PY) -c 'import pyrt; pyrt.get_device()'
opencl: $(STAMP_RUN)
	@if ! $(OPENCL_CHECK) >/dev/null 2>&1; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "no OpenCL device compiles kernels here: installing Debian's PoCL (pocl-opencl-icd)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq pocl-opencl-icd; \
	  fi; \
	  $(OPENCL_CHECK) || { echo "no usable OpenCL device: run 'sudo apt-get install pocl-opencl-icd' (Debian/Ubuntu) or install a GPU vendor's OpenCL, then make test"; exit 1; }; \
	fi

# POV-Ray 3.7 is the reference renderer the tests compare against (Debian package povray).
povray:
	@if ! command -v povray >/dev/null; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing POV-Ray 3.7 (Debian package povray)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq povray; \
	  else \
	    echo "POV-Ray is missing: run 'sudo apt-get install povray' (Debian/Ubuntu), then make test"; \
	    exit 1; \
	  fi; \
	fi

wheel: $(STAMP_RUN)
	$(PY) -m pip wheel -q --no-deps -w dist .

clean:
	rm -rf $(VENV) dist build .pytest_cache
