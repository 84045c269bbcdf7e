# Two commands on a fresh machine (Python >= 3.10 with venv and pip):
#   make demo   # set up .venv with the runtime dependencies and run the main job
#   make test   # add the test extras (pytest, ruff, mypy, playwright, pdoc); run the linter,
#               # the type checker and the tests
#   make docs   # the API reference from the docstrings, into docs/api/html
# singav is installed in editable mode; pip runs with -qq (errors only), which also hides
# setuptools' editable-install notice.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= out/paper
PIP := $(BIN)/python -m pip -qq --disable-pip-version-check

.PHONY: demo test typecheck docs install clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --upgrade pip

$(BIN)/.runtime: pyproject.toml | $(BIN)/python
	$(PIP) install -e .
	touch $@

$(BIN)/.installed: pyproject.toml | $(BIN)/python
	$(PIP) install -e '.[test]'
	touch $@ $(BIN)/.runtime

install: $(BIN)/.installed

demo: $(BIN)/.runtime
	$(BIN)/singav reproduce --out $(OUT)

test: $(BIN)/.installed
	$(BIN)/ruff check .
	$(MAKE) --no-print-directory typecheck
	$(BIN)/python -m pytest

# mypy on the core and the baselines ([tool.mypy] in pyproject.toml): baselines/ installs as
# singav.baselines, so the check runs on a tree of links that puts it there
TYPECHECK := build/typecheck
typecheck: $(BIN)/.installed
	rm -rf $(TYPECHECK) && mkdir -p $(TYPECHECK)/singav
	for e in singav/*; do ln -s ../../../$$e $(TYPECHECK)/singav/; done
	ln -s ../../../baselines $(TYPECHECK)/singav/baselines
	cd $(TYPECHECK) && ../../$(BIN)/mypy --config-file ../../pyproject.toml

docs: $(BIN)/.installed
	$(BIN)/python docs/api/build.py

clean:
	rm -rf $(VENV) out build *.egg-info docs/api/html
