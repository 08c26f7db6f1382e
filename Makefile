# Two commands matter: `make run` (set up, then run the main job) and
# `make test` (set up, lint with ruff, then run the tests). Both install what they need.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: sysdeps install run test test-quick bench diagrams clean

# Debian packages, checked on every run (cheap when present): graphviz renders the Drake
# diagrams, chromium is the headless browser of the replay's test. Each is skipped if present.
sysdeps:
	@command -v dot >/dev/null 2>&1 || { \
	  echo "installing graphviz (renders Drake diagrams)"; \
	  (apt-get update -qq && apt-get install -y -qq --no-install-recommends graphviz) >/dev/null 2>&1 \
	  || echo "warning: graphviz could not be installed; diagrams fall back to .dot text"; }
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing chromium (headless browser: the test that looks at the Meshcat replay)"; \
	  (apt-get update -qq && apt-get install -y -qq --no-install-recommends chromium) >/dev/null 2>&1 \
	  || echo "warning: chromium could not be installed; the replay's browser test is skipped"; }

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	@touch $(STAMP)

install: sysdeps $(STAMP)

run: sysdeps $(STAMP)
	$(BIN)/yaw-drake run --out $(OUT)

# Both test targets lint first ([tool.ruff] in pyproject.toml): a lint failure fails the run.
test: sysdeps $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

test-quick: sysdeps $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -m "not slow"

bench: $(STAMP)
	$(BIN)/yaw-drake bench

diagrams: sysdeps $(STAMP)
	$(BIN)/yaw-drake diagram --out diagrams

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache
