# Entry points of the project; every target but lint first runs scripts/setup.sh
# (idempotent, seconds when nothing changed).
SHELL := /bin/bash
QUICK ?= 0
RUFF_PATHS := $(wildcard ros2_ws/src tests bench scripts conftest.py)

.PHONY: setup demo test bench sweep optimize validity lint mutants

setup:
	bash scripts/setup.sh

demo: setup
	bash scripts/demo.sh

test: setup
	bash scripts/test.sh

bench: setup
	bash scripts/bench.sh

sweep: setup
	QUICK=$(QUICK) bash scripts/sweep.sh

optimize: setup
	QUICK=$(QUICK) bash scripts/optimize.sh

validity: setup
	QUICK=$(QUICK) bash scripts/validity.sh

# Mutation testing (slow; run on demand like bench): make mutants [GROUPS="energy bag"]
mutants: setup
	bash scripts/mutants.sh $(GROUPS)

lint: setup
	.venv/bin/ruff check $(RUFF_PATHS)
