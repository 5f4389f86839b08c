# edl-bench entry points. Everything runs from the repo's own .venv, which `setup` keeps up
# to date (scripts/setup.sh: a no-op in well under a second when nothing changed).
#   make setup               create/update .venv (pins, edl_msgs, editable install)
#   make run [ARGS=...]      setup, then `edl run ARGS`
#   make test                setup, ruff, import contracts, every test tier (what CI runs)
#   make test-fast           setup, pytest without the slow tests (the inner loop)
# PYTEST_ARGS=... is passed to pytest. PYTEST_JOBS=N (default 2, one per core) runs the
# tests on N workers (pytest-xdist), one test file to a worker at a time; 0 runs them serially. PYTEST_ALLOW_NO_TESTS=1 (default 0) counts
# pytest exit code 5 ("no tests collected") as success (off: tests exist).

SHELL := /bin/bash
.DEFAULT_GOAL := help

VENV := .venv
PY := $(VENV)/bin/python
ARGS ?=
PYTEST_ARGS ?=
PYTEST_JOBS ?= 2
PYTEST_ALLOW_NO_TESTS ?= 0

# DDS settings are not made here: every bench process gets them from edl_bench/dds.py
# (config/dds/loopback.xml: loopback and shared memory only). ROS_AUTOMATIC_DISCOVERY_RANGE=
# LOCALHOST would not do it: it limits discovery peers, yet binds every interface.

# $(call run_pytest,ENV-ASSIGNMENTS,MARKER-EXPRESSION): pytest over tests/ in two runs, each
# run whatever the other gave (the first failure's exit status wins; exit 5 handled): every
# test but the real-time ones on PYTEST_JOBS workers, then the real-time ones (marker
# `realtime`: paced on the wall clock, their timing figures mean something only on a quiet
# machine) alone, serially. MARKER-EXPRESSION (e.g. "not slow") narrows both.
define run_pytest
no5() { if [ "$$1" -eq 5 ] && [ "$(PYTEST_ALLOW_NO_TESTS)" = 1 ]; then \
  echo "make: pytest collected no tests (exit 5); counted as success (PYTEST_ALLOW_NO_TESTS=1)" >&2; \
  echo 0; else echo "$$1"; fi; }; \
a=0; $(1) $(PY) -m pytest -q -n $(PYTEST_JOBS) --dist loadfile tests \
  -m "not realtime$(if $(2), and ($(2)))" $(PYTEST_ARGS) || a=$$?; \
b=0; $(1) $(PY) -m pytest -q tests -m "realtime$(if $(2), and ($(2)))" $(PYTEST_ARGS) || b=$$?; \
a=$$(no5 $$a); b=$$(no5 $$b); \
if [ "$$a" -ne 0 ]; then exit "$$a"; fi; exit "$$b"
endef

.PHONY: help setup run test test-fast

help:
	@sed -n '1,9p' Makefile | sed 's/^# \{0,1\}//'

setup:
	@bash scripts/setup.sh

run: setup
	$(VENV)/bin/edl run $(ARGS)

test: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/lint-imports --no-cache
	@$(call run_pytest,)

test-fast: setup
	@$(call run_pytest,,not slow)
