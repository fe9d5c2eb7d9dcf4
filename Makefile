# Rational Linkages for FreeCAD.  `make demo` runs the main job, `make test` every test.
# Both first run tools/setup.sh, which installs what is missing (idempotent).
# `make test` runs every suite on this machine's FreeCAD (0.20 on Debian 12) on both cores;
# `make test-freecad1` runs the FreeCAD and GUI suites again under FreeCAD 1.0 in a Debian 13
# root (tools/test-freecad1.sh; built once, outside the checkout).  CI (.ci/run) runs both
# and fails if either fails.
SHELL := /bin/bash
PYTHON := /usr/bin/python3
FREECAD_VERSION = $$(freecadcmd -c 'import FreeCAD; print(".".join(FreeCAD.Version()[:3]))' \
	2>/dev/null | tail -n 1)

# pytest-xdist: TEST_WORKERS processes, each with its own FreeCAD; a module (its fixtures, its
# GUI session) stays on one worker, and the slowest modules go first (tests/conftest.py)
TEST_WORKERS ?= 2
PARALLEL = -n $(TEST_WORKERS) --dist loadscope

.PHONY: demo test test-freecad1 setup benchmark

setup:
	@tools/setup.sh >/dev/null

demo: setup
	@tools/run.sh $(PYTHON) examples/demo.py

test: setup
	@echo "=== FreeCAD $(FREECAD_VERSION) ($$(. /etc/os-release; echo "$$PRETTY_NAME")," \
	    "$$($(PYTHON) -V)): tests ==="
	@status=0; start=$$SECONDS; \
	    tools/run.sh $(PYTHON) -m pytest $(PARALLEL) --durations=25 tests || status=$$?; \
	    echo "make test: $$((SECONDS - start)) s in all, exit $$status"; exit $$status

test-freecad1:
	@tools/test-freecad1.sh $(PARALLEL) --durations=25 tests/freecad tests/gui

benchmark: setup
	@for b in core interpolation collision frames clearance animation explorer export dynamics demo; do \
	    echo "=== benchmarks/bench_$$b.py ==="; \
	    tools/run.sh $(PYTHON) benchmarks/bench_$$b.py || exit $$?; done
