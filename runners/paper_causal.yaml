# The paper's experiment (runners/paper.yaml) with the causal multi-hypothesis predictor in
# place of the script-reading oracle: the same drivers (same seeds), the same settings.
name: paper_causal
description: Tables II and III with the causal predictor
seed: 2026
seeds: 200
scenarios:
  - ../sumo_scenarios/hard_brake/scenario.yaml
  - ../sumo_scenarios/cut_in/scenario.yaml
gaps: [8.5, 13.5, 18.5]
methods: [mdp, pomdp, pomdp_delay, mdp_true, ttc, rule, ttc_reissue, rule_reissue]
set:
  # the paper's cost-only decision rule, as this run was measured (warnsim's default adds the
  # risk bound planner.max_collision_risk: results/aeb_layer, results/robustness_tight)
  planner.max_collision_risk: null
  # the warning system alone (warnsim's default adds the independent AEB layer)
  aeb.independent: false
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
  # the paper's take-over: the driver's reflex brake (BRAKE, a_decelerate for T_R, then SAFE);
  # warnsim's default is the automatic emergency braking (takeover.model: aeb)
  takeover.model: reflex
  planner.predictor: causal
  # exact perception, as the paper's experiment (warnsim's default is the production sensors)
  sensors.preset: ideal
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
