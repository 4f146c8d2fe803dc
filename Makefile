# The README's two commands: `make run` (set up + the main job) and `make test` (set up + tests).
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup run test lint protocols paper-causal robustness networks

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

# The main job: the paper's experiment (runners/paper.yaml: 9600 closed-loop episodes) swept
# into results/paper/ and reported. --resume makes a second run reuse what is there.
run: setup
	$(BIN)/warnsim sweep runners/paper.yaml --out results/paper --resume
	$(BIN)/warnsim report results/paper

# The protocol library (runners/protocols.yaml: 18 000 episodes) into results/protocols/.
protocols: setup
	$(BIN)/warnsim sweep runners/protocols.yaml --out results/protocols --resume
	$(BIN)/warnsim report results/protocols

# The paper's experiment with the causal predictor (runners/paper_causal.yaml).
paper-causal: setup
	$(BIN)/warnsim sweep runners/paper_causal.yaml --out results/paper_causal --resume
	$(BIN)/warnsim report results/paper_causal

# Model mismatch (runners/robustness.yaml: 28 800 episodes) into results/robustness/.
robustness: setup
	$(BIN)/warnsim sweep runners/robustness.yaml --out results/robustness --resume
	$(BIN)/warnsim report results/robustness

# Other networks (runners/networks.yaml: the curved road, the motorway with SUMO traffic).
networks: setup
	$(BIN)/warnsim sweep runners/networks.yaml --out results/networks --resume
	$(BIN)/warnsim report results/networks

lint: setup
	$(BIN)/ruff check .

test: setup lint
	$(BIN)/pytest
