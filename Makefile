PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

DEMO := out/quickstart
# Chromium for the HTML report test (tests/test_report_html.py): Debian's package.
CHROMIUM := $(shell command -v chromium || command -v chromium-browser || command -v google-chrome)

.PHONY: demo test test-slow lint bench clean browser docs

$(STAMP): pyproject.toml
	test -d $(VENV) || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[test,notebook,docs]"
	touch $(STAMP)

# Fly the quick start, write its report, check its expect: block (a failed check does
# not stop the demo), then print the report to open and the run to replay.
demo: $(STAMP)
	$(BIN)/harness run campaigns/quickstart.yaml --out $(DEMO)
	$(BIN)/harness report $(DEMO) --html
	-$(BIN)/harness check campaigns/quickstart.yaml --out $(DEMO) --quiet
	$(BIN)/harness summary $(DEMO)

test: $(STAMP) browser
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports
	$(BIN)/mypy
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet
	HARNESS_REQUIRE_BROWSER=1 $(BIN)/python -m pytest -n 2 --dist loadfile --harness-workers 1

# The scenario checks marked `slow: true` alone: the six studies beyond the paper
# (stage1_duration, _kstick, _qreading, _cmde_limits, _wide, _category2; ~30 s on 2 idle
# cores; make test runs them too). pytest's two workers each fly a campaign in-process.
test-slow: $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadfile -m slow --harness-workers 1 campaigns/

# Installs Debian's chromium (about 400 MB, 30 s) when missing; needs root and apt-get.
browser:
ifeq ($(CHROMIUM),)
	@if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
		apt-get update -qq && apt-get install -y -qq --no-install-recommends chromium; \
	else \
		echo "make test needs Chromium for the HTML report test: apt-get install chromium" \
		     "(as root), or run pytest directly to skip that test"; exit 1; \
	fi
endif

lint: $(STAMP)
	$(BIN)/ruff check . && $(BIN)/ruff format --check . && $(BIN)/lint-imports && $(BIN)/mypy

# The documentation site at http://127.0.0.1:8000 (mkdocs.yml; make test builds it strictly).
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs serve

bench: $(STAMP)
	$(BIN)/python benchmarks/table.py

clean:
	rm -rf $(VENV) out
