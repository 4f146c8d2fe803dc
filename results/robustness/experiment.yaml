name: robustness
seed: 2028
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
- 50
- 51
- 52
- 53
- 54
- 55
- 56
- 57
- 58
- 59
- 60
- 61
- 62
- 63
- 64
- 65
- 66
- 67
- 68
- 69
- 70
- 71
- 72
- 73
- 74
- 75
- 76
- 77
- 78
- 79
- 80
- 81
- 82
- 83
- 84
- 85
- 86
- 87
- 88
- 89
- 90
- 91
- 92
- 93
- 94
- 95
- 96
- 97
- 98
- 99
scenarios:
- ../../sumo_scenarios/hard_brake/scenario.yaml
- ../../sumo_scenarios/cut_in/scenario.yaml
gaps:
- 8.5
- 13.5
- 18.5
methods:
- none
- mdp
- pomdp
- pomdp_delay
- ttc
- rule
config: null
set:
  aeb.independent: false
  estimator.initial_belief:
    blind: 0.99
    safe: 0.01
  truth.driver.preset: literature
  planner.predictor: oracle
  sensors.preset: ideal
grid:
  driver.preset:
  - literature
  - paper
  truth.driver.T_D:
  - dist: normal
    mean: 0.9
    std: 0.15
    low: 0.5
    high: 1.5
  - dist: lognormal
    median: 1.4
    sigma: 0.35
    low: 0.6
    high: 4.0
  truth.driver.non_responder_share:
  - 0.0
  - 0.15
  - 0.3
  truth.driver.brake_decel:
  - 4.9
  - dist: normal
    mean: 4.9
    std: 2.65
    low: 2.0
    high: 9.0
grid_drivers: same
method_set:
  pomdp_delay:
    planner.takeover_cost: -10000.0
    planner.discount: 1.0
    planner.horizon: 16
