# Scenarios on other networks (README, "Scenarios"): the paper's two on the curved road, the
# on-ramp merge, and the three-lane motorway with SUMO's own traffic; every method, the paper experiment's
# population and settings, 50 drivers each. `make networks` -> results/networks/.
name: networks
description: the paper's scenarios on a curved road, a merge, a motorway with SUMO traffic
seed: 2029
seeds: 50
scenarios:
  - ../sumo_scenarios/curved/hard_brake.yaml
  - ../sumo_scenarios/curved/cut_in.yaml
  - ../sumo_scenarios/merge/scenario.yaml
  - ../sumo_scenarios/motorway/scenario.yaml
methods: [none, mdp, pomdp, pomdp_delay, mdp_true, ttc, rule, ttc_reissue, rule_reissue]
set:
  # the paper's cost-only decision rule, as this run was measured (warnsim's default adds the
  # risk bound planner.max_collision_risk: results/aeb_layer, results/robustness_tight)
  planner.max_collision_risk: null
  # the warning system alone (warnsim's default adds the independent AEB layer)
  aeb.independent: false
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
  # run with the paper's assumptions (warnsim's defaults are the causal predictor and the
  # production sensors): the script-reading oracle predictor and exact perception
  planner.predictor: oracle
  sensors.preset: ideal
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
