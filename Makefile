# Two commands do all the set-up on a fresh machine:
#   make run    create .venv, install, simulate the four paper worlds, write out/
#   make test   create .venv if missing, install, run the tests
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test bench clean venv diagrams

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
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

bench: $(STAMP)
	$(BIN)/drake-adaptive bench

clean:
	rm -rf out .pytest_cache
