# UN Regulation No. 157 (ALKS), Annex 4 test scenarios, as the ASAM OSC-ALKS-scenarios
# templates (asam-oss/OSC-ALKS-scenarios, Scenarios/ALKS_Scenario_4.x_*.xosc, read) encode
# them, at the ego speed of 60 km/h (16.67 m/s) those templates use:
# - 4.3_2 FollowLeadVehicleEmergencyBrake: the lead, 33.3 m ahead (reference points) at the
#   ego's speed, brakes at 9.81 m/s^2 to a standstill;
# - 4.4_1 CutInNoCollision: a vehicle in the adjacent lane, 20 km/h slower than the ego, cuts
#   in when the free longitudinal distance falls below 30 m, lateral speed at most 2 m/s;
# - 4.5_1 CutOutFullyBlocking: the lead, 38.3 m ahead at the ego's speed, cuts out when its
#   free distance to a stopped obstacle in the lane falls below 50 m, lateral speed at most
#   2 m/s (the template's obstacle is a pedestrian; a stopped car here).
# Ours: bumper gaps from the templates' reference-point distances minus a 5 m car; the brake of
# 4.3_2 begins at 1 s (the template: after 10 s of steady driving); the initial positions make
# the cut-in and cut-out triggers fire about 1 s in; a lane change takes 2.5 s (SUMO's
# continuous lane change is linear: 3.2 m at the mean speed of a sinusoidal profile that peaks
# at 2 m/s, 2 / (pi / 2) = 1.27 m/s). The regulation's reference driver (0.75 s, 0.774 g) is
# not modelled: the ego is this tool's human driver, who starts BLIND.
family: un_r157
source: UN R157 Annex 4 scenarios as in the ASAM OSC-ALKS-scenarios templates 4.3_2, 4.4_1, 4.5_1
base:
  sumocfg: protocols.sumocfg
  step_length: 0.1
  duration: 10.0
  lane_width: 3.2
  vehicle_types:
    ego: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 2.0, decel: 9.0, emergency_decel: 9.0,
          tau: 1.5, delta: 4.0}
    car: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 1.0, decel: 9.81,
          emergency_decel: 9.81, tau: 1.5, delta: 4.0}
  ego: {speed: 16.667, lane: 0, position: 150.0, vtype: ego}
  dangerous: {speed: 16.667, lane: 0, d_gap: 28.333, vtype: car, manoeuvres: []}
cases:
  deceleration:
    kind: hazard
    description: 4.3_2, the lead (28.3 m bumper gap) brakes at 9.81 m/s^2 to a stop at 1 s
    set:
      dangerous.manoeuvres: [{type: stop, start: 1.0, decel: 9.81}]
    pass: {no_collision: true}
  cut_in:
    kind: hazard
    description: 4.4_1, a vehicle 20 km/h slower cuts in when the gap falls below 30 m
    set:
      dangerous.speed: 11.111
      dangerous.lane: 1
      dangerous.d_gap: 35.0
      dangerous.manoeuvres: [{type: cut_in, duration: 2.5, trigger: {gap_below: 30.0}}]
    pass: {no_collision: true}
  cut_out:
    kind: hazard
    description: 4.5_1, the lead cuts out 50 m before a stopped car, revealing it
    set:
      dangerous.d_gap: 33.333
      dangerous.manoeuvres:
        - {type: cut_out, to_lane: 1, duration: 2.5, trigger: {gap_below: 50.0, to: obstacle}}
      scripted: [{id: obstacle, lane: 0, offset: 110.0, speed: 0.0, vtype: car}]
    pass: {no_collision: true}
