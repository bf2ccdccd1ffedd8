PYTHON ?= $(shell command -v python3.11 || command -v python3)
STAMP  := .venv/.installed-stamp

# Exactly the versions the workbook is tested with (requirements.txt: every version pinned,
# every file hashed), then kinlib from this folder. Any Python >= 3.11.
$(STAMP): pyproject.toml requirements.txt
	test -x .venv/bin/python || $(PYTHON) -m venv .venv
	.venv/bin/python -m pip install --quiet --require-hashes --no-deps -r requirements.txt
	.venv/bin/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

## lab: JupyterLab on the workbook, bound to localhost
lab: $(STAMP)
	.venv/bin/jupyter lab --ServerApp.ip=127.0.0.1 $(if $(filter 0,$(shell id -u)),--allow-root) --ServerApp.root_dir=notebooks
