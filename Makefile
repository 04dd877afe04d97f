# Two entry points: `make demo` and `make test`. Both create .venv if missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test docs lint bench clean browser

$(STAMP): pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev,docs]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m monolayer.demo --out out

test: $(STAMP) browser
	$(BIN)/python -m pytest -q

# The browser test of `monolayer explore` (tests/test_explore.py) drives Debian's chromium
# through chromium-driver. Installed here when missing and we are root; otherwise the test
# fails saying so (MONOLAYER_NO_BROWSER=1 turns it into a skip).
browser:
	@if [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
		echo "installing chromium and chromium-driver for the browser test"; \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
			--no-install-recommends chromium chromium-driver; \
	else \
		echo "warning: no /usr/bin/chromium + /usr/bin/chromedriver and not root with apt-get:" \
			"the browser test will fail (MONOLAYER_NO_BROWSER=1 skips it)"; \
	fi

# The documentation site in site/ (MkDocs, strict: a warning fails the build), with the
# tutorials executed (tests/test_docs.py builds it without executing them, and
# tests/test_tutorials.py runs them).
docs: $(STAMP)
	MONOLAYER_DOCS_EXECUTE=true NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

lint: $(STAMP)
	$(BIN)/ruff check . && $(BIN)/ruff format --check .

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_growth_rate.py
	$(BIN)/python benchmarks/bench_freeboundary.py
	$(BIN)/python benchmarks/bench_fig4e.py
	$(BIN)/python benchmarks/bench_linear_solvers.py
	$(BIN)/python benchmarks/bench_steppers.py
	$(BIN)/python benchmarks/bench_explore.py
	NUMBA_NUM_THREADS=1 $(BIN)/python benchmarks/bench_sweeps.py

clean:
	rm -rf $(VENV) out .pytest_cache site .cache
	find src -name "*.nbi" -delete -o -name "*.nbc" -delete
