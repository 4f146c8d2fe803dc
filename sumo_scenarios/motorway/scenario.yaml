# A three-lane motorway with random background traffic from SUMO flows: the ego at 20 m/s in
# the middle lane behind a car that brakes hard from 20 to 5 m/s at 6 m/s^2 at t = 2 s, while
# SUMO's own traffic (one flow over all lanes, speed factors drawn per vehicle, SUMO's
# lane-change model on) comes up from behind at up to 120 km/h and changes lanes around the
# ego. SUMO's seed is the episode's: the same seed, the same traffic.
name: motorway
sumocfg: motorway.sumocfg
step_length: 0.1
duration: 15.0
lane_width: 3.5           # m, as in road.edg.xml

vehicle_types:
  car: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 1.5, decel: 2.0, emergency_decel: 9.0,
        tau: 1.2, delta: 4.0}
  leader: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 1.0, decel: 6.0, emergency_decel: 9.0,
           tau: 1.5, delta: 4.0}
  ego: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 2.0, decel: 9.0, emergency_decel: 9.0,
        tau: 1.5, delta: 4.0}

ego: {speed: 20.0, lane: 1, position: 90.0, vtype: ego}

dangerous:
  speed: 20.0
  lane: 1
  d_gap: 25.0
  vtype: leader
  manoeuvres:
    - {type: brake, start: 2.0, target_speed: 5.0, decel: 6.0}

background:
  - {id: right_ahead, lane: 0, offset: 40.0, speed: 19.0, vtype: car}
  - {id: left_ahead, lane: 2, offset: 60.0, speed: 24.0, vtype: car}

traffic:
  lane_change: true
  flows:
    - {id: traffic, vtype: car, vehs_per_hour: 5400, depart_lane: random,
       depart_speed: desired, depart_pos: base, speed_factor: "norm(1.0,0.1,0.8,1.2)"}
