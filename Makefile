# Every target creates and uses .venv by itself: `make test` on a fresh clone installs first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
SCENARIO ?= crossing
EPISODES ?= 3
SEED ?= 1000
POLICY ?= sumo
OUT ?= runs

.PHONY: install test eval bench networks clean

install: $(STAMP)

# torch==2.13.0 first: the CPU build on this machine's disk, so no multi-GB CUDA build is fetched.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[dev]'
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q

eval: $(STAMP)
	$(PY) -m sfdpo_sumo evaluate --policy $(POLICY) --scenario $(SCENARIO) --episodes $(EPISODES) --seed $(SEED) --out $(OUT)/eval-$(POLICY)-$(SCENARIO)

bench: $(STAMP)
	$(PY) -m sfdpo_sumo bench --scenario $(SCENARIO) --out $(OUT)/bench-$(SCENARIO).json

networks: $(STAMP)
	$(PY) -m sfdpo_sumo networks

clean:
	rm -rf $(VENV) *.egg-info .pytest_cache
