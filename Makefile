# Two commands matter: `make run` (set up, then run the main job) and
# `make test` (set up, then run the tests). Both install what they need.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: install run test bench diagrams clean

$(STAMP): pyproject.toml
	@command -v dot >/dev/null 2>&1 || { \
	  echo "installing graphviz (renders Drake diagrams)"; \
	  (apt-get update -qq && apt-get install -y -qq --no-install-recommends graphviz) >/dev/null 2>&1 \
	  || echo "warning: graphviz could not be installed; diagrams fall back to .dot text"; }
	@test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	@touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	$(BIN)/yaw-drake run --out $(OUT)

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/yaw-drake bench

diagrams: $(STAMP)
	$(BIN)/yaw-drake diagram --out diagrams

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache
