name: aeb_layer_paper
seed: 2026
seed_list:
- 0
- 1
- 2
- 3
- 4
- 5
- 6
- 7
- 8
- 9
- 10
- 11
- 12
- 13
- 14
- 15
- 16
- 17
- 18
- 19
- 20
- 21
- 22
- 23
- 24
- 25
- 26
- 27
- 28
- 29
- 30
- 31
- 32
- 33
- 34
- 35
- 36
- 37
- 38
- 39
- 40
- 41
- 42
- 43
- 44
- 45
- 46
- 47
- 48
- 49
scenarios:
- ../../sumo_scenarios/hard_brake/scenario.yaml
- ../../sumo_scenarios/cut_in/scenario.yaml
gaps:
- 8.5
- 13.5
- 18.5
methods:
- none
- pomdp
- pomdp_delay
- ttc
- rule
config: null
set:
  estimator.initial_belief:
    blind: 0.99
    safe: 0.01
  planner.predictor: causal
  sensors.preset: production
grid:
  aeb.independent:
  - false
  - true
  planner.max_collision_risk:
  - null
  - 0.0001
grid_drivers: same
method_set:
  pomdp_delay:
    planner.takeover_cost: -10000.0
    planner.discount: 1.0
    planner.horizon: 16
