# Two commands on a fresh machine (Python >= 3.10 with venv and pip):
#   make demo   # set up .venv with the runtime dependencies and run the main job
#   make test   # add the test extras (pytest, ruff, playwright, pdoc); run the linter and tests
#   make docs   # the API reference from the docstrings, into docs/api/html
# singav is installed in editable mode; pip runs with -qq (errors only), which also hides
# setuptools' editable-install notice.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= out/paper
PIP := $(BIN)/python -m pip -qq --disable-pip-version-check

.PHONY: demo test docs install clean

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
	$(BIN)/python -m pytest

docs: $(BIN)/.installed
	$(BIN)/python docs/api/build.py

clean:
	rm -rf $(VENV) out build *.egg-info docs/api/html
