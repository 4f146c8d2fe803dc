# The paper's cut-in on the curved road (road.edg.xml: a 1000 m-radius arc), otherwise
# identical to ../cut_in/scenario.yaml: the episodes are the straight road's (tested).
# Cut-in (paper section VI-A, Fig. 5b): a vehicle at 8 m/s in the adjacent lane, d_gap ahead
# of the ego (bumper to bumper), changes into the ego's lane. d_gap is swept over
# {8.5, 13.5, 18.5} m in the paper; --gap overrides the default here.
name: cut_in_curved
sumocfg: curved.sumocfg
step_length: 0.1          # s (paper)
duration: 8.0             # s (paper)
lane_width: 3.2           # m, as in road.edg.xml

vehicle_types:
  # Background traffic: SUMO's IDM with a real-data calibration (Treiber / MovSim configs:
  # a 1.0 m/s^2, b 1.5 m/s^2, T 1.5 s, s0 2 m, delta 4; emergencyDecel 9 m/s^2 as SUMO).
  car: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 1.0, decel: 1.5, emergency_decel: 9.0,
        tau: 1.5, delta: 4.0}
  ego: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 2.0, decel: 9.0, emergency_decel: 9.0,
        tau: 1.5, delta: 4.0}

ego: {speed: 11.0, lane: 0, position: 150.0, vtype: ego}

dangerous:
  speed: 8.0
  lane: 1
  d_gap: 13.5
  vtype: car
  # SUMO's continuous lane change over 2 s; the vehicle overlaps the ego's lane about 0.45 s
  # in (its near edge crosses the lane line) and switches lane index half-way.
  manoeuvre: {type: cut_in, start: 0.0, duration: 2.0}

background:
  - {id: follower, lane: 0, offset: -20.0, speed: 11.0, vtype: car}   # 15 m bumper gap behind
  - {id: leader_far, lane: 0, offset: 70.0, speed: 11.0, vtype: car}  # far ahead in ego lane
  - {id: left_back, lane: 1, offset: -15.0, speed: 8.0, vtype: car}
  - {id: left_front, lane: 1, offset: 45.0, speed: 8.0, vtype: car}
