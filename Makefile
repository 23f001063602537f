# Two commands do all the set-up on a fresh machine:
#   make run    create .venv, install, simulate the four paper worlds, write out/
#   make test   create .venv if missing, install, run the tests
#   make notebook   also install JupyterLab and open notebooks/tour.ipynb
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test bench clean venv diagrams notebook

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,navground]'
	touch $(STAMP)

run: $(STAMP)
	mkdir -p out
	$(BIN)/drake-adaptive simulate --plot-dir out

test: $(STAMP)
	DRAKE_DEPRECATION_RUNTIME_SEVERITY=error MPLBACKEND=Agg \
		$(BIN)/python -m pytest -q

# Rebuild diagrams/*.dot (and *.svg where Graphviz is installed) from the
# code; tests/test_graph.py fails while a committed graph is stale.
diagrams: $(STAMP)
	$(BIN)/python diagrams/regenerate.py

NOTEBOOK_STAMP := $(VENV)/.notebook

$(NOTEBOOK_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,navground,notebook]'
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
