PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# The browser tests drive Debian's chromium through Playwright, which must never download one.
CHROMIUM := /usr/bin/chromium
export PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD := 1

.PHONY: setup demo test lint typecheck mutation clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

$(CHROMIUM):
	apt-get update -qq
	DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium

setup: $(STAMP) $(CHROMIUM)

DEMO_TARGET ?= giraffe
DEMO_BLOCKS ?= giraffe
# the demo learns in its own lessons file, beside its runs, not in ~/.idfra
DEMO_LESSONS ?= runs/demo-lessons.sqlite

# The whole IDfRA loop with the offline agents: no API key, no network. Each iteration
# prints its shape score and the design move taken; the run stops when 3 in a row change
# nothing, and ends with the final design, its score and the GIF.
demo: $(STAMP)
	env -u OPENAI_API_KEY -u OPENAI_BASE_URL $(BIN)/idfra run "$(DEMO_TARGET)" --blocks $(DEMO_BLOCKS) --agent offline --lessons $(DEMO_LESSONS)

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks scripts
	$(BIN)/ruff format --check src tests benchmarks scripts

typecheck: $(STAMP)
	$(BIN)/mypy

# pytest-xdist workers (one per core by default); --dist loadfile (pyproject) keeps a test
# file on one worker, so a module-scoped fixture (a real run) is made once
TEST_WORKERS ?= auto

test: $(STAMP) $(CHROMIUM) lint typecheck
	$(BIN)/pytest -n $(TEST_WORKERS)

MUTATION_MODULES ?= inventory geometry check evaluation baseline
MUTATION_TIME_LIMIT ?= 1800
# the modules added since, for MUTATION_MODULES="$(MUTATION_NEWER)" (hours on 2 cores)
MUTATION_NEWER := statics experiment/results experiment/runner experiment/tasks survey \
	shape lessons sim/suction sim/timing export report

# mutmut on each module against its own tests (scratch copies under .mutation/); prints scores.
# A module is a name of scripts/mutation.py's table or any module or package of src/idfra
# written as a path (sim/timing, experiment/results).
mutation: $(STAMP)
	$(BIN)/python scripts/mutation.py $(MUTATION_MODULES) --max-children 1 --time-limit $(MUTATION_TIME_LIMIT)

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .mutation
