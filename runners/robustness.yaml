# Model mismatch (README, "Robustness"): the simulated drivers are the literature population
# (warnsim/data/presets/literature.yaml) and the planners believe either the same preset or
# the paper's; on top, the drivers depart further from any belief: a share who never respond
# to text, voice or alarm, and slower, more spread reactions (a secondary task slows an
# auditory warning's response by 148-221 ms, Mohebbi, Gray & Tan 2009; a surprise reaction is
# ~1.5 s, Green 2000), and every driver braking at 0.50 g or at its own
# (0.50 g, SD 0.27 g: Belkadi & Campbell 2017). The planners decide as warnsim's defaults do:
# an estimator that learns this driver's braking where the believed population spreads it
# (the literature preset; estimator.brake_decel_points) and the risk bound
# (planner.max_collision_risk). The take-over is warnsim's default, the AEB. The paper's
# scenarios at its three gaps (8.5 m: the tight one); 100 drivers per cell, the same drivers
# in every cell.
name: robustness
description: planners whose model of the driver is wrong, against the literature population
seed: 2028
seeds: 100
scenarios:
  - ../sumo_scenarios/hard_brake/scenario.yaml
  - ../sumo_scenarios/cut_in/scenario.yaml
gaps: [8.5, 13.5, 18.5]
methods: [none, mdp, pomdp, pomdp_delay, ttc, rule]
set:
  # the warning system alone (warnsim's default adds the independent AEB layer)
  aeb.independent: false
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
  truth.driver.preset: literature
  # run with the paper's assumptions (warnsim's defaults are the causal predictor and the
  # production sensors): the script-reading oracle predictor and exact perception
  planner.predictor: oracle
  sensors.preset: ideal
method_set:
  pomdp_delay: {planner.takeover_cost: -1.0e+4, planner.discount: 1.0, planner.horizon: 16}
grid:
  # what the estimator and the planners believe about the driver
  driver.preset: [literature, paper]
  # the simulated drivers: reactions as the preset, or slower with a long tail
  truth.driver.T_D:
    - {dist: normal, mean: 0.9, std: 0.15, low: 0.5, high: 1.5}
    - {dist: lognormal, median: 1.4, sigma: 0.35, low: 0.6, high: 4.0}
  truth.driver.non_responder_share: [0.0, 0.15, 0.3]
  # the simulated drivers' brake strength: every one at the mean, or each its own
  truth.driver.brake_decel:
    - 4.9
    - {dist: normal, mean: 4.9, std: 2.65, low: 2.0, high: 9.0}
