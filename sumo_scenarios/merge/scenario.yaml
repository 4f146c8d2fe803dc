# A motorway merge: the ego at 14 m/s in the main road's right lane; a car on the on-ramp at
# 10 m/s joins that lane about 18 m ahead of it (the ramp's junction lane starts at 367 m,
# where the merging car is at t = 3.5 s), scripted, so it takes its way whatever the ego does.
# In the ego's route coordinates the merging car is in its path from the moment its lane
# joins the ego's (README, "Scenarios"). The scenario's required dangerous vehicle drives
# harmlessly ahead in the left lane.
name: merge
sumocfg: merge.sumocfg
step_length: 0.1
duration: 10.0
lane_width: 3.2

vehicle_types:
  car: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 1.0, decel: 1.5, emergency_decel: 9.0,
        tau: 1.5, delta: 4.0}
  ego: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 2.0, decel: 9.0, emergency_decel: 9.0,
        tau: 1.5, delta: 4.0}

ego: {speed: 14.0, lane: 0, position: 300.0, vtype: ego}

dangerous:
  speed: 14.0
  lane: 1
  d_gap: 40.0
  vtype: car
  manoeuvres: []

scripted:
  - id: merging
    speed: 10.0
    vtype: car
    depart: {edge: ramp, lane: 0, pos: 208.0, route: ramp main_out}
