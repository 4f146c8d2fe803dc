"""Every predictor by name (``planner.predictor``): the causal one and those of
:mod:`warnsim.planner.prediction`. Kept apart from both so that neither imports the other."""

from __future__ import annotations

from warnsim.config import CausalParams
from warnsim.planner.causal import CausalPredictor
from warnsim.planner.prediction import (
    ConstantAcceleration,
    ConstantVelocity,
    Oracle,
    Predictor,
)
from warnsim.scenario import Scenario


def make_predictor(name: str, scenario: Scenario, causal: CausalParams | None = None,
                   step_length: float = 0.1, floor: float = 0.0) -> Predictor:
    """A predictor by name; only the ``oracle`` is handed the scenario. The causal one takes
    its section of the configuration and the planner's belief floor."""
    if name == "causal":
        if causal is None:
            raise ValueError("the causal predictor needs its settings (causal.*)")
        return CausalPredictor(causal, step_length, floor)
    if name == "oracle":
        return Oracle(scenario)
    if name == "constant_velocity":
        return ConstantVelocity()
    if name == "constant_acceleration":
        return ConstantAcceleration()
    raise ValueError(f"unknown predictor {name!r}; allowed: oracle, causal, "
                     "constant_velocity, constant_acceleration")
