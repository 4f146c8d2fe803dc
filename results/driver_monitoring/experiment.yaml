name: driver_monitoring
seed: 2027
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
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrs_30
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrs_50
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrs_80
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrm_50
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrm_80
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrb_2_12
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrb_6_12
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrb_2_40
- ../../sumo_scenarios/protocols/euro_ncap_ccr.yaml#ccrb_6_40
- ../../sumo_scenarios/protocols/nhtsa_fcw.yaml#lvs
- ../../sumo_scenarios/protocols/nhtsa_fcw.yaml#lvd
- ../../sumo_scenarios/protocols/nhtsa_fcw.yaml#lvm
- ../../sumo_scenarios/protocols/un_r157.yaml#deceleration
- ../../sumo_scenarios/protocols/un_r157.yaml#cut_in
- ../../sumo_scenarios/protocols/un_r157.yaml#cut_out
- ../../sumo_scenarios/protocols/nuisance.yaml#steady_following
- ../../sumo_scenarios/protocols/nuisance.yaml#lead_slowing_gently
- ../../sumo_scenarios/protocols/nuisance.yaml#lead_brakes_briefly
- ../../sumo_scenarios/protocols/nuisance.yaml#lead_accelerating_away
- ../../sumo_scenarios/protocols/nuisance.yaml#passing_adjacent
- ../../sumo_scenarios/protocols/nuisance.yaml#cut_in_far_ahead
gaps: null
methods:
- none
- pomdp
- pomdp_delay
- ttc
- rule
config: null
set:
  planner.max_collision_risk: null
  aeb.independent: false
  planner.predictor: causal
  sensors.preset: production
grid:
  driver.initial_mode:
  - safe
  - blind
  driver_monitoring.enabled:
  - false
  - true
grid_drivers: same
method_set:
  pomdp_delay:
    planner.takeover_cost: -10000.0
    planner.discount: 1.0
    planner.horizon: 16
