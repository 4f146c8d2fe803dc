# The tight family (sumo_scenarios/protocols/tight.yaml: tight-but-avoidable hazards) against
# the literature population (warnsim/data/presets/literature.yaml: each driver's own brake
# deceleration, 0.50 g with SD 0.27 g, and reaction), which the planners believe, with a share
# of drivers who never respond to text, voice or alarm (0 and 0.3; the planners believe
# none). The warning system alone: no independent AEB layer. warnsim's defaults otherwise
# (the causal predictor, the production sensors, the AEB take-over), and each of the two
# answers to the driver in the seat on and off: the estimator that learns this driver's
# braking (estimator.brake_decel_points: 7, or 1: BRAKE at the preset's a_decelerate,
# -4.9 m/s^2, the untruncated 0.50 g; the 7 points average 5.2 m/s^2) and the risk
# bound (planner.max_collision_risk: 1e-4, or null for the paper's cost-only rule). Every
# driver starts BLIND (prior 0.99 BLIND); pomdp_delay with its own settings, as in
# runners/paper.yaml; 20 drivers per case.
name: robustness_tight
description: the tight family, the literature population, the learned driver and the risk bound on and off
seed: 2029
seeds: 20
scenarios:
  - ../sumo_scenarios/protocols/tight.yaml
methods: [none, mdp, pomdp, pomdp_delay, ttc, rule]
set:
  aeb.independent: false
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
  driver.preset: literature
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
grid:
  estimator.brake_decel_points: [1, 7]
  planner.max_collision_risk: [null, 1.0e-4]
  truth.driver.non_responder_share: [0.0, 0.3]
