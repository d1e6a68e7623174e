# comotion — every target creates .venv when missing and installs the project into it from the
# lock files in locks/: exact versions with their hashes, so a fresh clone gets what was tested.
# uv installs them (itself installed by pip from locks/uv.txt, hashes checked); `make lock`
# refreshes the locks to the newest releases, `make test-latest` runs the suite on the newest
# releases and `make test-lowest` on the lowest the pyproject admits, each in a venv of its own.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
UV_HOME := .uv
UV := $(UV_HOME)/bin/uv
STAMP := $(VENV)/.installed-test
BENCH_STAMP := $(VENV)/.installed-dev
# The dev lock is a superset of the test lock: a venv set up for bench or lint also tests and demos.
ENV_STAMP = $(if $(wildcard $(BENCH_STAMP)),$(BENCH_STAMP),$(STAMP))
# Numba caches compiled kernels here, so JIT compilation happens once per machine (the
# test-latest and test-lowest venvs keep caches of their own). Numba invalidates a cached
# kernel when its own file changes, not when a layout constant it compiled in from another
# file does (a stale kernel then indexes past its buffers): the folder is named by a digest
# of every module that imports numba (tests/conftest.py computes the same one).
KERNEL_DIGEST := $(shell grep -rlE '^(import|from) numba' --include='*.py' src/comotion \
	| LC_ALL=C sort | xargs cat | sha256sum | cut -c1-16)
export NUMBA_CACHE_DIR ?= $(CURDIR)/.numba-cache/$(KERNEL_DIGEST)
export MPLBACKEND ?= Agg
# Small dense problems on 2 shared cores: threaded BLAS oversubscribes and runs up to 100x slower.
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
# Bytecode caching stays on under make even where the environment turns it off (a
# PYTHONDONTWRITEBYTECODE of 1): the test suite starts many Python processes (the xdist
# workers, CLI and server subprocesses, spawned pools), each of which would otherwise compile
# every module it imports from source again (numpy, scipy, matplotlib, mujoco and comotion:
# 3.4 of the 5.2 s CPU of importing comotion's experiments), and pytest would rewrite every
# test module again in each worker.
export PYTHONDONTWRITEBYTECODE :=
# uv uses the machine's python3 and never downloads an interpreter of its own.
export UV_PYTHON_DOWNLOADS := never
# robosuite's two-arm tasks need MuJoCo 3 (< 3.10) and numpy < 2, which the main lock's MuJoCo 4
# and numpy 2 exclude: they get a venv and a lock of their own (docs/robosuite.md).
RS_VENV := .venv-robosuite
RS_BIN := $(RS_VENV)/bin
RS_STAMP := $(RS_VENV)/.installed-robosuite
RS_NUMBA_CACHE := $(CURDIR)/.numba-cache-robosuite/$(KERNEL_DIGEST)
LOCK := $(UV) pip compile --quiet pyproject.toml --universal --python-version 3.11 --generate-hashes

.PHONY: demo test test-latest test-lowest bench lint lock clean help $(RS_VENV)

help:
	@echo "make demo   - set up .venv and .venv-robosuite and run 'comotion reproduce --quick' (report in ./comotion-report)"
	@echo "make test   - set up .venv and .venv-robosuite and run the test suite in both"
	@echo "make bench  - run the benchmarks side by side with peer libraries"
	@echo "make lint   - ruff check"
	@echo "make lock   - refresh locks/ to the newest releases the pyproject admits"
	@echo "make test-latest - the suite on the newest releases of every dependency (.venv-latest)"
	@echo "make test-lowest - the suite on the lowest releases the pyproject admits (.venv-lowest)"
	@echo "make .venv-robosuite - the venv of robosuite's two-arm tasks (locks/robosuite.txt)"

$(UV): locks/uv.txt
	$(PYTHON) -m venv $(UV_HOME)
	$(UV_HOME)/bin/python -m pip install --quiet --require-hashes --no-deps -r locks/uv.txt
	@touch $(UV)

$(BIN)/python: | $(UV)
	$(UV) venv --quiet --python $(PYTHON) $(VENV)

# pip sync makes the venv exactly the lock (removing what the lock no longer lists).
$(STAMP): locks/test.txt pyproject.toml | $(BIN)/python
	$(UV) pip sync --quiet --python $(BIN)/python --require-hashes locks/test.txt
	$(UV) pip install --quiet --python $(BIN)/python --no-deps -e .
	@rm -f $(BENCH_STAMP)
	@touch $(STAMP)

$(BENCH_STAMP): locks/dev.txt pyproject.toml | $(BIN)/python
	$(UV) pip sync --quiet --python $(BIN)/python --require-hashes locks/dev.txt
	$(UV) pip install --quiet --python $(BIN)/python --no-deps -e .
	@rm -f $(STAMP)
	@touch $(BENCH_STAMP)

# numpy 1.26 (robosuite pins numpy < 2) has wheels for CPython 3.9-3.12 only.
$(RS_STAMP): locks/robosuite.txt pyproject.toml | $(UV)
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info >= (3, 13) and "robosuite 1.5.2 needs numpy < 2, which has no wheels for Python %d.%d: run make with PYTHON=python3.12 (or 3.10, 3.11)" % sys.version_info[:2])'
	$(UV) venv --quiet --allow-existing --python $(PYTHON) $(RS_VENV)
	$(UV) pip sync --quiet --python $(RS_BIN)/python --require-hashes locks/robosuite.txt
	$(UV) pip install --quiet --python $(RS_BIN)/python --no-deps -e .
	@touch $(RS_STAMP)

$(RS_VENV): $(RS_STAMP)

demo: $(ENV_STAMP) $(RS_STAMP)
	$(BIN)/comotion reproduce --quick --out comotion-report
	@echo "report: $(CURDIR)/comotion-report/report.html"

# Two workers: --dist loadgroup keeps every test of one experiment's quick record on one worker
# (tests/experiments/conftest.py), so the record is made once; --no-loadscope-reorder hands the
# tests out in the order tests/conftest.py gives them (the longest first, tests marked slow
# before the rest) instead of the largest groups first.
XDIST := -n 2 --dist loadgroup --no-loadscope-reorder
RS_INSTALL_LOG := $(UV_HOME)/robosuite-install.log

# .venv-robosuite is installed while the main suite runs (mostly downloads and unpacking); its
# log is printed when the install fails, and an interrupted run stops the install too (a
# background job ignores the terminal's Ctrl-C).
test: $(ENV_STAMP) | $(UV)
	@$(MAKE) --no-print-directory $(RS_STAMP) > $(RS_INSTALL_LOG) 2>&1 & install=$$!; \
	trap 'kill $$install 2>/dev/null; exit 130' INT TERM; \
	$(BIN)/python -m pytest $(XDIST) -q; status=$$?; \
	if ! wait $$install; then cat $(RS_INSTALL_LOG); exit 1; fi; \
	exit $$status
	NUMBA_CACHE_DIR=$(RS_NUMBA_CACHE) $(RS_BIN)/python -m pytest $(XDIST) -q tests/robosuite_tasks tests/test_lock.py \
		tests/experiments/test_measured_unchanged.py

test-latest: | $(UV)
	$(UV) venv --quiet --allow-existing --python $(PYTHON) .venv-latest
	$(UV) pip install --quiet --python .venv-latest/bin/python --upgrade --refresh -e ".[test,bench]"
	.venv-latest/bin/comotion --version
	NUMBA_CACHE_DIR=$(CURDIR)/.numba-cache-latest/$(KERNEL_DIGEST) .venv-latest/bin/python -m pytest $(XDIST) -q

test-lowest: | $(UV)
	$(UV) venv --quiet --allow-existing --python $(PYTHON) .venv-lowest
	$(UV) pip install --quiet --python .venv-lowest/bin/python --resolution lowest-direct \
		--reinstall -e ".[test]"
	.venv-lowest/bin/comotion --version
	NUMBA_CACHE_DIR=$(CURDIR)/.numba-cache-lowest/$(KERNEL_DIGEST) .venv-lowest/bin/python -m pytest $(XDIST) -q

lock: | $(UV)
	$(LOCK) --upgrade --extra test -o locks/test.txt
	$(LOCK) --upgrade --extra dev -o locks/dev.txt
	$(LOCK) --upgrade --extra test --extra robosuite -o locks/robosuite.txt
	$(UV) pip compile --quiet locks/uv.in --universal --python-version 3.11 --generate-hashes \
		--upgrade -o locks/uv.txt

bench: $(BENCH_STAMP)
	$(BIN)/python benchmarks/run.py

lint: $(BENCH_STAMP)
	$(BIN)/ruff check src tests benchmarks examples

clean:
	rm -rf $(VENV) $(RS_VENV) .venv-latest .venv-lowest $(UV_HOME) .numba-cache* comotion-report .pytest_cache
