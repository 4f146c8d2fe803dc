# The protocol library (sumo_scenarios/protocols/): Euro NCAP CCR, NHTSA FCW, UN R157 and
# nuisance cases, every method, each with the script-reading oracle predictor (the paper's
# assumption, an upper bound), the constant-velocity one and the causal multi-hypothesis one
# (warnsim/planner/causal.py, the default), and with ideal sensors (the exact scene) and the
# production ones (warnsim/data/sensors/production.yaml, the default). 50 drivers per case,
# method, predictor and sensor setting, the same ones at every grid point. The drivers are
# the paper experiment's population (every driver starts BLIND; the estimator's prior is the
# population's) and pomdp_delay has its own planner settings, as in runners/paper.yaml. `warnsim report` writes protocols.csv / protocols.md.
name: protocols
description: standard test protocols with pass criteria, every method, three predictors, two sensor settings
seed: 2027
seeds: 50
scenarios:
  - ../sumo_scenarios/protocols/euro_ncap_ccr.yaml
  - ../sumo_scenarios/protocols/nhtsa_fcw.yaml
  - ../sumo_scenarios/protocols/un_r157.yaml
  - ../sumo_scenarios/protocols/nuisance.yaml
methods: [none, mdp, pomdp, pomdp_delay, mdp_true, ttc, rule, ttc_reissue, rule_reissue]
set:
  # the paper's cost-only decision rule, as this run was measured (warnsim's default adds the
  # risk bound planner.max_collision_risk: results/aeb_layer, results/robustness_tight)
  planner.max_collision_risk: null
  # the warning system alone (warnsim's default adds the independent AEB layer)
  aeb.independent: false
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
grid:
  sensors.preset: [ideal, production]
  planner.predictor: [oracle, constant_velocity, causal]
