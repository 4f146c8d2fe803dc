name: robustness_tight
seed: 2029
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
scenarios:
- ../../sumo_scenarios/protocols/tight.yaml#cut_in_18
- ../../sumo_scenarios/protocols/tight.yaml#cut_in_22
- ../../sumo_scenarios/protocols/tight.yaml#cut_in_8ms
- ../../sumo_scenarios/protocols/tight.yaml#lead_accelerates_then_stops
- ../../sumo_scenarios/protocols/tight.yaml#lead_brakes_close
- ../../sumo_scenarios/protocols/tight.yaml#cut_out_reveal
gaps: null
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
  driver.preset: literature
grid:
  estimator.brake_decel_points:
  - 1
  - 7
  planner.max_collision_risk:
  - null
  - 0.0001
  truth.driver.non_responder_share:
  - 0.0
  - 0.3
grid_drivers: same
method_set:
  pomdp_delay:
    planner.takeover_cost: -10000.0
    planner.discount: 1.0
    planner.horizon: 16
