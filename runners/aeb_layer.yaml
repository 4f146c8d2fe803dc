# The independent AEB layer (aeb.independent, warnsim/aeb.py) off and on: the protocol library
# (sumo_scenarios/protocols/: Euro NCAP CCR, NHTSA FCW, UN R157, nuisance) and the tight
# family (tight-but-avoidable hazards), with warnsim's defaults (the causal predictor, the
# production sensors, the AEB take-over), the protocol run's population (every driver starts
# BLIND, prior 0.99 BLIND; pomdp_delay with its own settings), 20 drivers per case. Off is
# the warning system alone; on, episodes.csv counts the layer's activations
# (aeb_activations, aeb_first_time). runners/aeb_layer_paper.yaml is the same for the
# paper's two scenes at their three gaps.
name: aeb_layer
description: the protocol library and the tight family with the independent AEB layer off and on
seed: 2027
seeds: 20
scenarios:
  - ../sumo_scenarios/protocols/euro_ncap_ccr.yaml
  - ../sumo_scenarios/protocols/nhtsa_fcw.yaml
  - ../sumo_scenarios/protocols/un_r157.yaml
  - ../sumo_scenarios/protocols/nuisance.yaml
  - ../sumo_scenarios/protocols/tight.yaml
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
