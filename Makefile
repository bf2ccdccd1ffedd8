# Every target bootstraps .venv first (a no-op when pyproject.toml is unchanged).
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
# JupyterLab bound to localhost; as root (a container) it needs --allow-root.
LAB    := $(BIN)/jupyter lab --ServerApp.ip=127.0.0.1 $(if $(filter 0,$(shell id -u)),--allow-root)

.PHONY: lab demo notebooks test data golden optima visible release grade bench clean-venv

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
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

## golden: regenerate the reference outputs in autograder/grader/golden/
golden: $(STAMP)
	$(BIN)/python -m autograder.grader.golden write

## optima: recompute the exact IK optima of the workbook's scenes (data/ik-optima.json)
optima: $(STAMP)
	$(BIN)/python -m autograder.lab.ik_optima write

## visible: recompute the visible cases students check themselves with (kinlib/visible_cases.json)
visible: $(STAMP)
	$(BIN)/python -m autograder.grader.visible write

## release: the student bundle in build/release (nbgrader strips the solutions; no autograder)
release: $(STAMP)
	$(BIN)/python -m autograder.grader.release --out build/release

## course: an nbgrader course folder for the workbook, e.g. make course DIR=~/course
##         (EXCHANGE=/srv/nbgrader/exchange on a server where each student has an account)
.PHONY: course
course: $(STAMP)
	$(BIN)/python -m autograder course init $(or $(DIR),course) $(if $(EXCHANGE),--exchange $(EXCHANGE))

## grade: grade submissions, e.g. make grade SUBMISSIONS="subs/*.ipynb" OUT=grades
grade: $(STAMP)
	$(BIN)/python -m autograder grade $(SUBMISSIONS) --out $(or $(OUT),grades) --workers 2

BENCH_STAMP := $(VENV)/.bench-stamp
$(BENCH_STAMP): pyproject.toml $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $(BENCH_STAMP)

## bench: every benchmark with its target in one run (one table, build/bench/bench.json; ~10 min);
## installs the bench extra first (Robotics Toolbox, Pinocchio: the peers of bench_peers.py)
bench: $(BENCH_STAMP)
	bash .ci/system-packages.sh
	$(BIN)/python tests/benchmarks/run_all.py

clean-venv:
	rm -rf $(VENV)

## gifs: the README's GIFs in docs/gifs (kinlib.export_gif with the reference; matplotlib, no browser)
.PHONY: gifs
gifs: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m autograder.lab.readme_gifs docs/gifs

## gradescope: the Gradescope autograder, build/autograder.zip (setup.sh, run_autograder, the source)
.PHONY: gradescope
gradescope: $(STAMP)
	$(BIN)/python -m autograder.grader.gradescope.build --out build/
