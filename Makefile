# npqft: `make test` and `make book` each bootstrap .venv from environment.txt first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.npqft-installed

.PHONY: test test-slow mutate book lint bootstrap clean chromium

bootstrap: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r environment.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -e .
	touch $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check npqft tests notebooks
	$(BIN)/ruff format --check npqft tests
	$(BIN)/nbstripout --verify --keep-id notebooks/*.ipynb
	$(BIN)/python -m npqft.chapters write-cells --check

# ruff; pytest (which also executes every notebook with its fast parameters into
# book/chapters/); every chapter's thesis comparisons against tests/known_differences/; then a
# strict book build from those executed notebooks, the checks that no built page loads
# anything from the network or shows raw TeX, a path, a truncated note or a python-control
# repr, and every page opened in headless Chromium.
test: lint
	rm -rf book/chapters book/_build
	NPQFT_BOOK_OUT=book/chapters $(BIN)/python -m pytest
	NPQFT_BOOK_OUT=book/chapters NPQFT_REQUIRE_BOOK=1 $(BIN)/python -m pytest -q tests/test_thesis_comparisons.py
	$(BIN)/npqft book --no-execute
	NPQFT_REQUIRE_BOOK=1 $(BIN)/python -m pytest -q tests/test_book_offline.py tests/test_book_pages.py
	$(MAKE) --no-print-directory chromium
	NPQFT_REQUIRE_BOOK=1 $(BIN)/python -m pytest -q tests/test_book_browser.py

# Headless Chromium for tests/test_book_browser.py: the Debian package, installed with
# apt-get where missing (as root, non-interactively); otherwise that test says why it fails.
chromium:
	@if command -v chromium >/dev/null 2>&1 || [ -x /usr/bin/chromium ]; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
		echo "installing chromium (apt-get)"; \
		DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium; \
	else \
		echo "chromium is missing and cannot be installed here (needs root and apt-get):"; \
		echo "  install the Debian package chromium, or set CHROMIUM=/path/to/chromium"; \
	fi

# The long-running tests (reference solutions of the driveline, ...), deselected by `make test`
# (pyproject's addopts say -m "not slow"; the -m here replaces that selection).
test-slow: $(STAMP)
	$(BIN)/python -m pytest -m slow

# Mutation testing with mutmut, one module at a time on one worker (tests/mutation/run.py,
# results in build/mutation/; see tests/mutation/RESULTS.md). Not part of `make test`.
# MODULES=ident make mutate; MUTATE_ARGS="--sample 0.3 --seed 17" for a seeded sample.
MODULES     ?= ident bounds fit nmp templates driveline
MUTATE_ARGS ?=
mutate: $(STAMP)
	for m in $(MODULES); do $(BIN)/python tests/mutation/run.py $$m $(MUTATE_ARGS) || exit 1; done

# Execute every chapter with its default (full) parameters and build the HTML book strictly.
book: $(STAMP)
	rm -rf book/_build
	$(BIN)/npqft book
	@echo "open book/_build/html/index.html"

clean:
	rm -rf book/_build book/chapters results .pytest_cache
