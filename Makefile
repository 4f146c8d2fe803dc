# The README's two commands: `make run` (set up + the main job) and `make test` (set up + tests).
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup run test lint

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

# The main job. Until the paper's sweep exists, the most complete thing: closed-loop episodes
# of both scenarios at the paper's middle gap, an unwarned BLIND driver and a take-over.
run: setup
	$(BIN)/warnsim run sumo_scenarios/hard_brake/scenario.yaml --method none --gap 13.5 --seed 0 --out results/episode/hard_brake_none
	$(BIN)/warnsim run sumo_scenarios/hard_brake/scenario.yaml --method schedule --schedule 0:takeover --gap 13.5 --seed 0 --out results/episode/hard_brake_takeover
	$(BIN)/warnsim run sumo_scenarios/cut_in/scenario.yaml --method none --gap 13.5 --seed 0 --out results/episode/cut_in_none

lint: setup
	$(BIN)/ruff check .

test: setup lint
	$(BIN)/pytest
