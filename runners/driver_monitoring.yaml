# Driver monitoring with warnsim's defaults: the protocol library (sumo_scenarios/protocols/)
# with the causal predictor, the production sensors and the estimator's default prior (0.5
# BLIND / 0.5 SAFE), for an attentive driver (starts SAFE: eyes on the road, follows the lead)
# and an inattentive one (starts BLIND), the driver-monitoring camera off and on
# (warnsim/dms.py). Every grid point meets the same 20 drivers per case (grid_drivers: same):
# an attentive and an inattentive driver of one replicate draw the same action noise, and the
# camera's readings come from a stream of their own. pomdp_delay has its own planner
# settings, as in runners/protocols.yaml. `warnsim report` writes protocols.csv / protocols.md.
name: driver_monitoring
description: the protocol library with the defaults, attentive and inattentive drivers, camera off and on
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
  # the defaults, written out: what `warnsim config` prints
  planner.predictor: causal
  sensors.preset: production
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
grid:
  driver.initial_mode: [safe, blind]
  driver_monitoring.enabled: [false, true]
