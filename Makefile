# Every target bootstraps .venv first from the lock (a no-op while the lock is unchanged).
# Any Python >= 3.11 (python3.11 if there is one): make test PYTHON=python3.13 builds
# .venv-3.13 beside .venv, so two Pythons never share a venv.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
PY_VERSION := $(shell $(PYTHON) -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)
VENV   ?= $(if $(filter command line,$(origin PYTHON)),.venv-$(PY_VERSION),.venv)
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
# The exact versions installed (docs/dependencies.md): exported from uv.lock by `make lock`.
LOCK   := requirements/test.txt
# JupyterLab bound to localhost; as root (a container) it needs --allow-root.
LAB    := $(BIN)/jupyter lab --ServerApp.ip=127.0.0.1 $(if $(filter 0,$(shell id -u)),--allow-root)

.PHONY: help lab demo notebooks test data golden optima visible release grade bench clean-venv lock

## help: every target with what it does (this list)
help:
	@sed -n 's/^## //p' $(firstword $(MAKEFILE_LIST))

# pip installs exactly the lock (--require-hashes: each file checked; --no-deps: nothing
# resolved on the day), then this project from the folder with the locked setuptools.
$(STAMP): pyproject.toml $(LOCK)
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "$(PYTHON) is Python %d.%d; the workbook needs Python 3.11 or newer (make ... PYTHON=python3.11)" % sys.version_info[:2])'
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps -r $(LOCK)
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python -m pip check
	touch $(STAMP)

## lab: JupyterLab on the workbook, bound to localhost
lab: $(STAMP)
	$(LAB) --ServerApp.root_dir=notebooks/source

## test: the whole test suite (CI=true makes optional-resource tests mandatory)
# Two workers, each taking whole test files (their module fixtures are built once):
# much of the suite waits on servers, browsers and sandboxed children, so two
# files at a time keep both cores busy. TEST_WORKERS=0 runs everything in one process.
TEST_WORKERS ?= 2
test: $(STAMP)
	bash .ci/system-packages.sh
	$(BIN)/python -m pytest --durations=25 $(if $(filter-out 0,$(TEST_WORKERS)),-n $(TEST_WORKERS) --dist loadfile)

## demo: the lecturer's page, Voila (no code shown) on http://127.0.0.1:8866 (PORT=... to change);
##       a preheated kernel (the page is ready when opened), idle kernels culled
demo: $(STAMP)
	$(BIN)/python -m autograder.lab.lecture.serve voila $(if $(PORT),--port $(PORT))

## demo-lab: the lecturer's notebook (every widget, code shown) in JupyterLab on 127.0.0.1:8888
##           (PORT=... to change), without nbgrader's menus
.PHONY: demo-lab
demo-lab: $(STAMP)
	$(BIN)/python -m autograder.lab.lecture.serve lab $(if $(PORT),--port $(PORT))

## notebooks: rebuild notebooks/source and notebooks/demo from notebooks/text
notebooks: $(STAMP)
	$(BIN)/python notebooks/build.py

## data: regenerate the project's own rigs in data/ (deterministic)
data: $(STAMP)
	$(BIN)/python -m data.generate_rigs

## readme-tables: rewrite README.md's tables of the assignment functions from kinlib/assignment/functions.py
.PHONY: readme-tables
readme-tables: $(STAMP)
	$(BIN)/python -m kinlib.assignment.readme_tables

## golden: regenerate the reference outputs in autograder/grader/golden/
golden: $(STAMP)
	$(BIN)/python -m autograder.grader.golden write

## optima: recompute the exact IK optima of the workbook's scenes (data/ik-optima.json)
optima: $(STAMP)
	$(BIN)/python -m autograder.lab.ik_optima write

## visible: recompute the visible cases students check themselves with (kinlib/visible_cases.json)
visible: $(STAMP)
	$(BIN)/python -m autograder.distribute.visible write

## release: the student bundle in build/release (nbgrader strips the solutions; no autograder);
##          COURSE_DATA=DIR bundles the course's rigs from DIR as course-data/ (where allowed)
release: $(STAMP)
	$(BIN)/python -m autograder.distribute.release --out build/release $(if $(COURSE_DATA),--course-data "$(COURSE_DATA)")

## course: an nbgrader course folder for the workbook, e.g. make course DIR=~/course
##         (EXCHANGE=/srv/nbgrader/exchange on a server where each student has an account;
##         STUDENT_PYTHON=/opt/kinematics-workbook/python: a venv every student account can run;
##         JUPYTERHUB=1: also a JupyterHub for the class, see the course's README)
.PHONY: course
course: $(STAMP)
	$(BIN)/python -m autograder course init $(or $(DIR),course) $(if $(EXCHANGE),--exchange $(EXCHANGE)) $(if $(STUDENT_PYTHON),--student-python "$(STUDENT_PYTHON)") $(if $(JUPYTERHUB),--jupyterhub)

## grade: grade submissions, e.g. make grade SUBMISSIONS="subs/*.ipynb" OUT=grades
# UNSANDBOXED=1: grade with resource limits only where bubblewrap cannot work (every output says so)
grade: $(STAMP)
	$(BIN)/python -m autograder grade $(SUBMISSIONS) --out $(or $(OUT),grades) --workers 2 $(if $(UNSANDBOXED),--unsandboxed)

BENCH_STAMP := $(VENV)/.bench-stamp
$(BENCH_STAMP): requirements/bench.txt $(STAMP)
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps -r requirements/bench.txt
	$(BIN)/python -m pip check
	touch $(BENCH_STAMP)

## bench: every benchmark with its target in one run (one table, build/bench/bench.json; ~10 min);
##        installs the bench extra first (Robotics Toolbox, Pinocchio: the peers of bench_peers.py)
bench: $(BENCH_STAMP)
	bash .ci/system-packages.sh
	$(BIN)/python tests/benchmarks/run_all.py

## clean-venv: remove the venv (the next target builds it again from the lock)
clean-venv:
	rm -rf $(VENV)

## gifs: the GIFs of docs/lecturer.md in docs/gifs (kinlib.export_gif with the reference; matplotlib, no browser)
.PHONY: gifs
gifs: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m autograder.lab.readme_gifs docs/gifs

## gradescope: the Gradescope autograder, build/autograder.zip (setup.sh, run_autograder, the source)
.PHONY: gradescope
gradescope: $(STAMP)
	$(BIN)/python -m autograder.distribute.gradescope.build --out build/ $(if $(UNSANDBOXED),--unsandboxed)

## gradescope-check: Gradescope's run_autograder here, on one submission (SUBMISSION=FILE_OR_FOLDER):
##                   the zip built and unpacked as Gradescope does; results in build/gradescope-check/
.PHONY: gradescope-check
gradescope-check: $(STAMP)
	@test -n "$(SUBMISSION)" || { echo "make gradescope-check SUBMISSION=FILE_OR_FOLDER (what the student uploads)" >&2; exit 2; }
	$(BIN)/python -m autograder.distribute.gradescope.check "$(SUBMISSION)"

## lock: resolve every dependency anew (newest allowed by pyproject.toml, for Python 3.11 and
##       newer on every platform) into uv.lock, and export the files installs read:
##       requirements/test.txt, requirements/bench.txt, requirements/student-accounts.txt,
##       release_files/requirements.txt, gradescope/requirements.txt
UV_VERSION := 0.13.15
UV         := build/uv-$(UV_VERSION)/bin/uv
lock: $(UV)
	$(UV) lock --upgrade
	$(MAKE) lock-export
## lock-export: the exported files again from uv.lock as it is (tests/workbook/test_lock.py checks they agree)
.PHONY: lock-export
lock-export: $(UV)
	$(UV) export --quiet --frozen --no-emit-project --no-dev --extra test --group build -o requirements/test.txt
	$(UV) export --quiet --frozen --no-emit-project --no-dev --extra test --extra bench --group build -o requirements/bench.txt
	$(UV) export --quiet --frozen --no-emit-project --no-default-groups --only-group workbook --only-group build -o autograder/distribute/release_files/requirements.txt
	$(UV) export --quiet --frozen --no-emit-project --no-default-groups --only-group student-accounts --only-group build -o requirements/student-accounts.txt
	$(UV) export --quiet --frozen --no-emit-project --no-default-groups --only-group gradescope -o autograder/distribute/gradescope/requirements.txt
$(UV):
	$(PYTHON) -m venv build/uv-$(UV_VERSION)
	build/uv-$(UV_VERSION)/bin/python -m pip install --quiet uv==$(UV_VERSION)
