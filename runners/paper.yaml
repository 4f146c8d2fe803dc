# The paper's closed-loop experiment (section VI): both scenarios, the three gaps, 200
# drivers per cell, the paper's methods, our delay-aware and oracle searchers, and the two
# baselines in both their escalating and re-issuing forms.
name: paper
description: Tables II and III of the paper, reproduced and extended
seed: 2026
seeds: 200
scenarios:
  - ../sumo_scenarios/hard_brake/scenario.yaml
  - ../sumo_scenarios/cut_in/scenario.yaml
gaps: [8.5, 13.5, 18.5]
methods: [mdp, pomdp, pomdp_delay, mdp_true, ttc, rule, ttc_reissue, rule_reissue]
# The estimator's prior is this population's: every driver starts BLIND (paper VI-A); 1 % is
# kept on SAFE so that an attentive driver is still recognised (README, "The paper's
# experiment"). It applies to every method; only the planners use a belief.
set:
  # the warning system alone (warnsim's default adds the independent AEB layer)
  aeb.independent: false
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
  # the paper's take-over: the driver's reflex brake (BRAKE, a_decelerate for T_R, then SAFE);
  # warnsim's default is the automatic emergency braking (takeover.model: aeb)
  takeover.model: reflex
  # the paper's assumptions, pinned against warnsim's defaults (the causal predictor and the
  # production sensors): an accurate predictor that reads the scenario's script (an upper
  # bound: no car has it) and exact perception
  planner.predictor: oracle
  sensors.preset: ideal
  # the paper's cost-only decision rule (warnsim's default also bounds each decision's
  # collision probability: planner.max_collision_risk)
  planner.max_collision_risk: null
# pomdp_delay's own planner settings (README, "The paper's experiment"): it values a
# take-over at -1e4 instead of the paper's -1e8 (below that, residual blind probabilities
# drive repeated alarms that startle attentive drivers into reflex brakes), and plans over
# 8 s without discount, the quantity the tables report. Chosen on tuning seeds disjoint from
# these (experiment seed 99) as the setting maximising pomdp_delay's own objective,
# reward_traj plus warning costs with take-overs charged the paper's full -1e8 (it never took
# over there).
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
