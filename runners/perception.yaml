# What the car can know: the protocol library (sumo_scenarios/protocols/: Euro NCAP CCR,
# NHTSA FCW, UN R157 and nuisance cases) with the causal predictor and every deciding
# method, with ideal sensors (the exact scene) and the production preset
# (warnsim/data/sensors/production.yaml, the default), the driver-monitoring camera off and
# on. runners/perception_degraded.yaml is the third sensor setting (production with twice
# its noise and latency and half its range) on the same drivers: a grid point of the
# experiment format is one value per dotted key, and a combined setting of several sensor
# keys is not one. The drivers are the protocol run's population (runners/protocols.yaml:
# every driver starts BLIND, the estimator's prior is the population's) and pomdp_delay has
# its own planner settings, as there. `warnsim report` writes protocols.csv / protocols.md.
name: perception
description: the protocol library with ideal and production sensors, camera off and on
seed: 2027
seeds: 20
scenarios:
  - ../sumo_scenarios/protocols/euro_ncap_ccr.yaml
  - ../sumo_scenarios/protocols/nhtsa_fcw.yaml
  - ../sumo_scenarios/protocols/un_r157.yaml
  - ../sumo_scenarios/protocols/nuisance.yaml
methods: [none, pomdp, pomdp_delay, ttc, rule]
set:
  # the paper's cost-only decision rule, as this run was measured (warnsim's default adds the
  # risk bound planner.max_collision_risk: results/aeb_layer, results/robustness_tight)
  planner.max_collision_risk: null
  # the warning system alone (warnsim's default adds the independent AEB layer)
  aeb.independent: false
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
  planner.predictor: causal
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
grid:
  sensors.preset: [ideal, production]
  driver_monitoring.enabled: [false, true]
