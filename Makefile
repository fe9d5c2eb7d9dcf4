# Rational Linkages for FreeCAD.  `make demo` runs the main job, `make test` every test.
# Both first run tools/setup.sh, which installs what is missing (idempotent).
# `make test` runs every suite on this machine's FreeCAD (0.20 on Debian 12), then
# `make test-freecad1`: the FreeCAD and GUI suites under FreeCAD 1.0 in a Debian 13 root
# (tools/test-freecad1.sh; built once, outside the checkout).  It fails if either run fails.
SHELL := /bin/bash
PYTHON := /usr/bin/python3
FREECAD_VERSION = $$(freecadcmd -c 'import FreeCAD; print(".".join(FreeCAD.Version()[:3]))' \
	2>/dev/null | tail -n 1)

.PHONY: demo test test-freecad1 setup benchmark

setup:
	@tools/setup.sh >/dev/null

demo: setup
	@tools/run.sh $(PYTHON) examples/demo.py

test: setup
	@echo "=== FreeCAD $(FREECAD_VERSION) ($$(. /etc/os-release; echo "$$PRETTY_NAME")," \
	    "$$($(PYTHON) -V)): tests ==="
	@status=0; tools/run.sh $(PYTHON) -m pytest --durations=25 tests || status=$$?; \
	    tools/test-freecad1.sh || status=$$((status ? status : $$?)); exit $$status

test-freecad1:
	@tools/test-freecad1.sh

benchmark: setup
	@for b in core interpolation collision frames clearance animation explorer export demo; do \
	    echo "=== benchmarks/bench_$$b.py ==="; \
	    tools/run.sh $(PYTHON) benchmarks/bench_$$b.py || exit $$?; done
