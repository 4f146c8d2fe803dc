# The third sensor setting of runners/perception.yaml: the production preset with twice its
# noise (range, range rate, lateral) and latency (0.2 s) and half its range (radar 80 m,
# camera 75 m), laid over the preset (the keys left out keep production's: detection
# probabilities, clutter, fields of view, the tracker). Everything else as there: the same
# seed, cases, methods and drivers (grid_drivers: same, so each replicate is the same
# driver as in results/perception/), the driver-monitoring camera off and on.
name: perception_degraded
description: the protocol library with degraded sensors (production, 2x noise and latency, half range)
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
  sensors:
    preset: production
    radar: {range_max: 80.0, sigma_range: 0.2, sigma_range_rate: 0.24, sigma_lateral: 0.6,
            latency: 0.2}
    camera: {range_max: 75.0, sigma_range_frac: 0.15, sigma_range_rate: 2.0,
             sigma_lateral: 0.2, latency: 0.2}
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
grid:
  driver_monitoring.enabled: [false, true]
