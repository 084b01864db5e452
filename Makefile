# One virtual environment (.venv) serves every target; it is (re)built when
# pyproject.toml changes. `make demo` and `make test` are the README's Quick start.
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test,plot,view,viewtest]'
	touch $@

.PHONY: setup demo test bench clean
setup: $(BIN)/.installed

demo: $(BIN)/.installed
	$(BIN)/mq-scenario run configs/scenarios/task1_rigid_ekf.yaml --out runs/demo

test: $(BIN)/.installed
	$(BIN)/python -m pytest -q

bench: $(BIN)/.installed
	for b in bench/*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) runs .pytest_cache
