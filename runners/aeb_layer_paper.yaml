# The independent AEB layer off and on in the paper's two scenes (hard brake, cut-in) at its
# three gaps, with warnsim's defaults (the causal predictor, the production sensors, the AEB
# take-over) and the paper's population (every driver starts BLIND, prior 0.99 BLIND;
# pomdp_delay with its own settings), 50 drivers per cell. See runners/aeb_layer.yaml.
name: aeb_layer_paper
description: the paper's scenes with the independent AEB layer off and on
seed: 2026
seeds: 50
scenarios:
  - ../sumo_scenarios/hard_brake/scenario.yaml
  - ../sumo_scenarios/cut_in/scenario.yaml
gaps: [8.5, 13.5, 18.5]
methods: [none, pomdp, pomdp_delay, ttc, rule]
set:
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
  planner.predictor: causal
  sensors.preset: production
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
grid:
  aeb.independent: [false, true]
  # the paper's cost-only decision rule, and warnsim's default risk bound
  planner.max_collision_risk: [null, 1.0e-4]
