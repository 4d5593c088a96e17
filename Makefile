# Every target creates and uses .venv by itself: `make test` on a fresh clone installs first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
SCENARIO ?= crossing
EPISODES ?= 3
SEED ?= 0
EVAL_SEED ?= 1000
POLICY ?= sumo
OUT ?= runs
ALGO ?= sfdpo
# Empty: the trainer's own default (TrainConfig.steps, 150,000 env steps), the one place it is set.
STEPS ?=
WORKERS ?= 2
EVAL_EPISODES ?= 50
RUN ?= $(OUT)/$(ALGO)-$(SCENARIO)-s$(SEED)
# The final policy, as Table 1 evaluates it (experiments/table1/README.md); best.pt is the validation's pick.
CHECKPOINT ?= $(RUN)/checkpoints/latest.pt
LINT_PATHS := sfdpo_sumo tests experiments

.PHONY: install install-ray lint format test test-fast train eval eval-checkpoint bench networks networks-check networks-table table1 table1-eval table1-final tune clean

install: $(STAMP)

# torch==2.13.0 first: the CPU build on this machine's disk, so no multi-GB CUDA build is fetched.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[dev]'
	touch $(STAMP)

# Ray, for `train --backend ray` (an optional extra).
install-ray: $(STAMP)
	$(PY) -m pip install -q -e '.[dev,ray]'

# ruff (lint and format check) over the code, mypy over the package; configured in pyproject.toml.
lint: $(STAMP)
	$(VENV)/bin/ruff check $(LINT_PATHS)
	$(VENV)/bin/ruff format --check $(LINT_PATHS)
	$(VENV)/bin/mypy

# What `make lint` checks, fixed where ruff can: formatting, import order and the like.
format: $(STAMP)
	$(VENV)/bin/ruff format $(LINT_PATHS)
	$(VENV)/bin/ruff check --fix $(LINT_PATHS)

# Test processes side by side (pytest-xdist), each with its own SUMO: one per core of this machine.
TEST_JOBS ?= 2

test: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_JOBS)

# The package's tests that start no training run (`slow` marks those); `make test` adds those and the
# studies' own tests (experiments/tests/).
test-fast: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_JOBS) -m "not slow" tests

# The settings `make train` starts from, as `python -m sfdpo_sumo train` does: the "shield" preset (the
# safety shield, stopping short of the line and minding the vehicles already in the junction, with PETs
# where paths meet; scenario/scenario.py SETTINGS_PRESETS), as Table 1's shield rows and the networks
# table. `make train PRESET=bare` trains the learner alone; TRAIN_SET="KEY=VALUE ..." goes on top.
PRESET ?= shield
TRAIN_SET ?=

# Trains ALGO on SCENARIO, then evaluates its final policy (CHECKPOINT) on held-out traffic seeds (EVAL_SEED..).
# A run folder that exists is resumed (with the settings it started with), so `make train` again continues it.
train: $(STAMP)
	$(PY) -m sfdpo_sumo train --scenario $(SCENARIO) --algo $(ALGO) $(if $(STEPS),--steps $(STEPS)) --seed $(SEED) \
		--workers $(WORKERS) --out $(RUN) --preset $(PRESET) $(if $(TRAIN_SET),--set $(TRAIN_SET)) \
		$$(test -f $(RUN)/checkpoints/latest.pt && echo --resume)
	$(PY) -m sfdpo_sumo evaluate --checkpoint $(CHECKPOINT) --scenario $(SCENARIO) --episodes $(EVAL_EPISODES) \
		--seed $(EVAL_SEED) --out $(RUN)/eval-heldout

# Held-out evaluation of a trained checkpoint (traffic seeds from EVAL_SEED, never used in training).
eval-checkpoint: $(STAMP)
	$(PY) -m sfdpo_sumo evaluate --checkpoint $(CHECKPOINT) --scenario $(SCENARIO) --episodes $(EVAL_EPISODES) \
		--seed $(EVAL_SEED) --out $(RUN)/eval-heldout

eval: $(STAMP)
	$(PY) -m sfdpo_sumo evaluate --policy $(POLICY) --scenario $(SCENARIO) --episodes $(EPISODES) --seed $(EVAL_SEED) --out $(OUT)/eval-$(POLICY)-$(SCENARIO)

bench: $(STAMP)
	$(PY) -m sfdpo_sumo bench --scenario $(SCENARIO) --out $(OUT)/bench-$(SCENARIO).json

# The paper's Table 1 in three regimes (experiments/table1/): the crossing, crossing-allav (every
# vehicle an AV) and crossing-dense (every vehicle an AV, twice the demand); trains what is not
# committed yet, then writes table1-regimes.{md,png} from all three.
# TABLE1_CONFIGS=experiments/table1/config.toml: one study only.
TABLE1_CONFIGS ?= experiments/table1/config.toml experiments/table1/config-allav.toml experiments/table1/config-dense.toml
# Evaluations at a time, each one process with its own SUMO (the same results as one at a time).
TABLE1_JOBS ?= 2
table1: $(STAMP)
	for config in $(TABLE1_CONFIGS); do $(PY) experiments/table1/run.py --config $$config --jobs $(TABLE1_JOBS) || exit 1; done
	$(PY) experiments/table1/run.py --regimes

# Re-evaluates the committed policies of every regime and regenerates their tables.
table1-eval: $(STAMP)
	for config in $(TABLE1_CONFIGS); do $(PY) experiments/table1/run.py --eval --config $$config --jobs $(TABLE1_JOBS) || exit 1; done
	$(PY) experiments/table1/run.py --regimes

# The final tabulation: every regime's committed policies on the frozen test set (experiments/seed_sets.py),
# which nothing else reads, into table1*-seed60000.* and table1-regimes-seed60000.*.
table1-final: $(STAMP)
	for config in $(TABLE1_CONFIGS); do $(PY) experiments/table1/run.py --final --config $$config --jobs $(TABLE1_JOBS) || exit 1; done
	$(PY) experiments/table1/run.py --regimes --final

# The networks table (experiments/networks/): SFDPO trained as `make train` trains it on every shipped
# scenario and on two of SUMO's signalised networks, against SUMO's driver on the same held-out
# seeds, then one policy over a mix of networks; trains and evaluates what is not committed yet.
networks-table: $(STAMP)
	$(PY) experiments/networks/run.py

# The tuning study (experiments/tuning/): the same trials and budget per method; resumes after a kill.
# Its best settings go to experiments/table1/configs/, which `make table1` then trains with.
tune: $(STAMP)
	$(PY) experiments/tuning/run.py

networks: $(STAMP)
	$(PY) -m sfdpo_sumo networks

# Every road network the eclipse-sumo package ships (tools/game, tools/sumolib/scenario: 28), each
# evaluated with SUMO's own driver (`evaluate --policy sumo`) or refused, one line each; fails on a
# traceback or on more than 5 % of AV trips timed out (docs/networks.md).
CHECK_EPISODES ?= 1
networks-check: $(STAMP)
	$(PY) -m sfdpo_sumo networks --check --episodes $(CHECK_EPISODES)

clean:
	rm -rf $(VENV) *.egg-info .pytest_cache
