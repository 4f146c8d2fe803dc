name: cut_in
sumocfg: cut_in.sumocfg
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
  speed: 8.0
  lane: 1
  d_gap: 13.5
  vtype: car
  manoeuvre:
    type: cut_in
    start: 0.0
    duration: 2.0
background:
- id: follower
  lane: 0
  offset: -20.0
  speed: 11.0
  desired_speed: null
  vtype: car
- id: leader_far
  lane: 0
  offset: 70.0
  speed: 11.0
  desired_speed: null
  vtype: car
- id: left_back
  lane: 1
  offset: -15.0
  speed: 8.0
  desired_speed: null
  vtype: car
- id: left_front
  lane: 1
  offset: 45.0
  speed: 8.0
  desired_speed: null
  vtype: car
