PYTHON ?= $(shell command -v python3.11 || command -v python3)
STAMP  := .venv/.installed-stamp

$(STAMP): pyproject.toml
	test -x .venv/bin/python || $(PYTHON) -m venv .venv
	.venv/bin/python -m pip install --quiet --upgrade pip
	.venv/bin/python -m pip install --quiet -e .
	touch $(STAMP)

## lab: JupyterLab on the workbook, bound to localhost
lab: $(STAMP)
	.venv/bin/jupyter lab --ServerApp.ip=127.0.0.1 $(if $(filter 0,$(shell id -u)),--allow-root) --ServerApp.root_dir=notebooks
