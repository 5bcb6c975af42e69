# redarm top-level build. The two commands a newcomer runs: `make sim` and `make test`.
# Each area keeps its rules in mk/*.mk; this file only ties them together.
SHELL := /bin/bash
.DEFAULT_GOAL := help
ROOT := $(abspath .)
BUILD := $(ROOT)/build
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python

include mk/deps.mk
include mk/generate.mk
include mk/native.mk
include mk/firmware.mk
include mk/sim.mk
include mk/python.mk
include $(sort $(wildcard mk/extra-*.mk))

.PHONY: help test test-steps bench clean
help:
	@echo "make sim       the virtual robot (the real kernel ELF on simavr) with the web UI"
	@echo "make test      every test suite: native C++, firmware build, simulator end-to-end, pytest, browser"
	@echo "make firmware  build/mega-kernel/firmware.{elf,hex} for the Arduino Mega 2560"
	@echo "make venv      .venv with the host package: .venv/bin/redarm"
	@echo "make bench     benchmarks (host and native)"

# TEST_STEPS grows in each mk file; pytest runs last so its summary closes the output.
# The steps run in a second make, after deps: the mk files take their source lists from
# the installed packages (the Arduino core's wildcard, pkg-config), which a fresh machine
# only has once deps has run, and make reads those lists when it parses the files.
test: deps
	@$(MAKE) --no-print-directory test-steps
test-steps: $(TEST_STEPS) pytest
	@echo "make test: all suites passed"

bench: $(BENCH_STEPS)

clean:
	rm -rf $(BUILD)
