name: hard_brake
sumocfg: hard_brake.sumocfg
step_length: 0.1
duration: 8.0
lane_width: 3.2
vehicle_types:
  car:
    length: 5.0
    width: 1.8
    min_gap: 2.0
    accel: 1.0
    decel: 1.5
    emergency_decel: 9.0
    tau: 1.5
    delta: 4.0
  leader:
    length: 5.0
    width: 1.8
    min_gap: 2.0
    accel: 1.0
    decel: 8.0
    emergency_decel: 9.0
    tau: 1.5
    delta: 4.0
  ego:
    length: 5.0
    width: 1.8
    min_gap: 2.0
    accel: 2.0
    decel: 9.0
    emergency_decel: 9.0
    tau: 1.5
    delta: 4.0
ego:
  speed: 11.0
  lane: 0
  position: 150.0
  vtype: ego
dangerous:
  speed: 12.0
  lane: 0
  d_gap: 13.5
  vtype: leader
  manoeuvre:
    type: brake
    start: 0.0
    target_speed: 8.0
    decel: 8.0
background:
- id: follower
  lane: 0
  offset: -20.0
  speed: 11.0
  desired_speed: null
  vtype: car
- id: left_back
  lane: 1
  offset: -12.0
  speed: 11.0
  desired_speed: null
  vtype: car
- id: left_front
  lane: 1
  offset: 25.0
  speed: 11.0
  desired_speed: null
  vtype: car
- id: left_far
  lane: 1
  offset: 60.0
  speed: 11.0
  desired_speed: null
  vtype: car
