# A small experiment: a few seconds on a laptop; used by the tests and `warnsim bench sweep`.
name: smoke
seed: 7
seeds: 4
scenarios:
  - ../sumo_scenarios/hard_brake/scenario.yaml
  - ../sumo_scenarios/cut_in/scenario.yaml
gaps: [8.5, 18.5]
methods: [pomdp, rule_reissue]
grid:
  driver.T_D: [0.8, 1.2]
