# Two commands do all the set-up on a fresh machine:
#   make run    create .venv, install, simulate the four paper worlds, write out/
#   make test   create .venv if missing, install, run every test (about
#               16 min on 2 cores; the slowest 15 and the skip reasons
#               are listed at the end)
#   make test-quick   the same without the tests marked slow
#   make notebook   also install JupyterLab and open notebooks/tour.ipynb
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test test-quick bench clean venv diagrams notebook

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(INSTALL) -e '.[test,navground]'
	touch $(STAMP)

# setuptools' editable install of this flat layout (drake_adaptive/ beside
# pyproject.toml) warns "Editable installation. Please be careful with
# folders ... with the same name as your package" (a BuildBackendWarning):
# nothing a user can act on, and pip's --quiet does not hide a build
# backend's warnings. This one warning is filtered, by its text, for the
# install step only.
INSTALL := PYTHONWARNINGS="ignore:Editable installation" \
	$(BIN)/python -m pip install --quiet

run: $(STAMP)
	mkdir -p out
	$(BIN)/drake-adaptive simulate --plot-dir out

PYTEST := DRAKE_DEPRECATION_RUNTIME_SEVERITY=error MPLBACKEND=Agg \
	$(BIN)/python -m pytest -q -rs --durations=15

# Every test (.ci/run runs this target).
test: $(STAMP)
	$(PYTEST)

# The tests not marked slow (pytest -m "not slow"): a few minutes.
test-quick: $(STAMP)
	$(PYTEST) -m "not slow"

# Rebuild diagrams/*.dot (and *.svg where Graphviz is installed) from the
# code; tests/test_graph.py fails while a committed graph is stale.
diagrams: $(STAMP)
	$(BIN)/python diagrams/regenerate.py

NOTEBOOK_STAMP := $(VENV)/.notebook

$(NOTEBOOK_STAMP): $(STAMP)
	$(INSTALL) -e '.[test,navground,notebook]'
	touch $(NOTEBOOK_STAMP)

# JupyterLab on the tour; it prints the URL to open (add --no-browser
# through JUPYTER_ARGS on a machine without a display). JupyterLab refuses
# to start as root (a container's usual user) without --allow-root.
ALLOW_ROOT := $(if $(filter 0,$(shell id -u)),--allow-root)
notebook: $(NOTEBOOK_STAMP)
	$(BIN)/jupyter lab $(ALLOW_ROOT) $(JUPYTER_ARGS) notebooks/tour.ipynb

bench: $(STAMP)
	$(BIN)/drake-adaptive bench

clean:
	rm -rf out .pytest_cache
