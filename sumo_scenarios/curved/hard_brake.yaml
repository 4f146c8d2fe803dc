# The paper's hard brake on the curved road (road.edg.xml: a 1000 m-radius arc), otherwise
# identical to ../hard_brake/scenario.yaml: the episodes are the straight road's (tested).
# Front hard brake (paper section VI-A, Fig. 5a): the leader ahead of the ego at 12 m/s
# brakes at its maximum deceleration to 8 m/s and holds it. d_gap is swept over
# {8.5, 13.5, 18.5} m in the paper; --gap overrides the default here.
name: hard_brake_curved
sumocfg: curved.sumocfg
step_length: 0.1          # s (paper)
duration: 8.0             # s (paper)
lane_width: 3.2           # m, as in road.edg.xml

vehicle_types:
  # Background traffic: SUMO's IDM with a real-data calibration (Treiber / MovSim configs:
  # a 1.0 m/s^2, b 1.5 m/s^2, T 1.5 s, s0 2 m, delta 4; emergencyDecel 9 m/s^2 as SUMO).
  car: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 1.0, decel: 1.5, emergency_decel: 9.0,
        tau: 1.5, delta: 4.0}
  # The leader must be able to brake at its maximum: 8 m/s^2 (the design's hard brake,
  # below SUMO's and MovSim's 9 m/s^2 emergency deceleration).
  leader: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 1.0, decel: 8.0, emergency_decel: 9.0,
           tau: 1.5, delta: 4.0}
  # The ego's speed is overridden every step by the driver model; its type gives its size.
  ego: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 2.0, decel: 9.0, emergency_decel: 9.0,
        tau: 1.5, delta: 4.0}

ego: {speed: 11.0, lane: 0, position: 150.0, vtype: ego}

dangerous:
  speed: 12.0
  lane: 0
  d_gap: 13.5
  vtype: leader
  manoeuvre: {type: brake, start: 0.0, target_speed: 8.0, decel: 8.0}

background:
  - {id: follower, lane: 0, offset: -20.0, speed: 11.0, vtype: car}   # 15 m bumper gap behind
  - {id: left_back, lane: 1, offset: -12.0, speed: 11.0, vtype: car}
  - {id: left_front, lane: 1, offset: 25.0, speed: 11.0, vtype: car}
  - {id: left_far, lane: 1, offset: 60.0, speed: 11.0, vtype: car}
