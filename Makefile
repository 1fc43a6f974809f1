PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# The browser tests drive Debian's chromium through Playwright, which must never download one.
CHROMIUM := /usr/bin/chromium
export PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD := 1

.PHONY: setup demo test pytest lint typecheck mutation clean

# venv's own pip installs the editable package (PEP 660) and the wheels: no upgrade first.
# --no-compile: pip would byte-compile every installed module, one after another (about 30
# CPU-s, most of them modules nothing here imports); Python compiles what is imported, once,
# where bytecode may be written (the demo and the tests run with it allowed).
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --no-compile -e '.[dev]'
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
	env -u OPENAI_API_KEY -u OPENAI_BASE_URL -u PYTHONDONTWRITEBYTECODE $(BIN)/idfra run "$(DEMO_TARGET)" --blocks $(DEMO_BLOCKS) --agent offline --lessons $(DEMO_LESSONS)

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks scripts
	$(BIN)/ruff format --check src tests benchmarks scripts

typecheck: $(STAMP)
	$(BIN)/mypy

# pytest-xdist workers: one per core and one more, because a part of the suite waits (on a
# Ray node starting, a scripted server's delay, a shared run another worker is making) and
# the extra worker keeps the cores busy meanwhile. --dist loadgroup (pyproject, scheduler in
# tests/scheduling.py) hands out single tests, and a file with a module-scoped fixture whole.
TEST_WORKERS ?= $(shell echo $$(( $$(nproc) + 1 )))

# ruff and mypy run beside pytest (mypy takes a core for about a minute on a fresh clone,
# while the workers start and between the suite's waits); `make test` fails when any of
# the three does, after the others have finished. Output is passed on line by line.
test: $(STAMP) $(CHROMIUM)
	@$(MAKE) --no-print-directory -j 3 --output-sync=line lint typecheck pytest

# The suite starts hundreds of Python processes (the CLI, Ray workers, servers): with
# bytecode caching on, each loads src/ and tests/ compiled once instead of compiling them
# again, even where the shell sets PYTHONDONTWRITEBYTECODE.
pytest: $(STAMP) $(CHROMIUM)
	env -u PYTHONDONTWRITEBYTECODE $(BIN)/pytest -n $(TEST_WORKERS)

MUTATION_MODULES ?= inventory geometry check evaluation baseline
MUTATION_TIME_LIMIT ?= 1800
# the modules added since, for MUTATION_MODULES="$(MUTATION_NEWER)" (hours on 2 cores)
MUTATION_NEWER := statics experiment/results experiment/runner experiment/tasks survey \
	shape lessons sim/suction sim/timing export report
# the stability analysis around statics, for MUTATION_MODULES="$(MUTATION_STABILITY)"
MUTATION_STABILITY := margins joints reach stack_proof robustness lp proven sim/protective \
	sim/clearpath

# mutmut on each module against its own tests (scratch copies under .mutation/); prints scores.
# A module is a name of scripts/mutation.py's table or any module or package of src/idfra
# written as a path (sim/timing, experiment/results).
mutation: $(STAMP)
	$(BIN)/python scripts/mutation.py $(MUTATION_MODULES) --max-children 1 --time-limit $(MUTATION_TIME_LIMIT)

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .mutation
