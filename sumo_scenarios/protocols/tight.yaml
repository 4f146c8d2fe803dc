# Tight-but-avoidable hazards: cases in which a take-over at the hazard's onset --
# the first decision (every 0.5 s) at which the ego closes on the vehicle in its path, as the
# report's avoidability check finds it -- still avoids the collision, but one 1.0-1.5 s later
# does not. The take-over is warnsim's AEB (up to 9 m/s^2, built up at 12.65 m/s^3: about
# 0.7 s to full braking, so it needs roughly v_rel * 0.36 s + v_rel^2 / 18 m of gap plus its
# 2 m margin). A warned driver of the literature population (0.9 s reaction, braking at
# 0.50 g with SD 0.27 g, so one in three below 4 m/s^2) has far less time than that, which is
# what these cases are for: a method must warn early, or take over, and not leave a
# weak-braking driver to it. The numbers are ours (measured here with the default drivers;
# tests/test_tight.py checks the onset take-over and the unwarned collision):
# - cut_in_18 / cut_in_22: the ego at 90 km/h, a car at 54 km/h (10 m/s slower) in the
#   adjacent lane changes into the ego's lane at t = 1.3 s, 25 / 29 m ahead (bumper gap, TTC
#   2.5 / 2.9 s), over 2.5 s as in un_r157's cut_in; it is in the ego's path from t = 1.9 s
#   (19 / 23 m), the onset is t = 2.0 s at 18 / 22 m (TTC 1.8 / 2.2 s). A take-over then
#   avoids it; one at 3.0 / 3.5 s (8 m ahead: 1.0 / 1.5 s late) collides.
# - cut_in_8ms: the same with a car 8 m/s slower (61 km/h), 23 m ahead at t = 1.3 s: onset
#   t = 2.0 s at 17.4 m (TTC 2.2 s); a take-over at 3.5 s (1.5 s late) collides.
# - lead_accelerates_then_stops: both at 90 km/h, the lead 25 m (1.0 s) ahead accelerates at
#   1.5 m/s^2 for 3 s (to 106 km/h; the gap opens to about 32 m), then brakes at 7 m/s^2 to a
#   standstill. It is below the ego's speed 0.64 s into the brake: onset t = 4.0 s, 33 m
#   (closing at 1.8 m/s); a take-over then avoids it, one at 5.5 s (1.5 s late) collides.
#   A driver who eased off while the lead pulled away has no more time than one who did not.
# - lead_brakes_close: the ego at 80 km/h, the lead 13.3 m (0.6 s) ahead at 81 km/h brakes
#   at 4 m/s^2 to a standstill from t = 1 s: onset t = 1.5 s at 13 m; a take-over at 3.0 s
#   (1.5 s late) collides. (From a 1.0 s headway the AEB still avoids it 2 s late: not tight.)
# - cut_out_reveal: both at 90 km/h (the lead 0.5 m/s faster), the lead 25 m ahead changes
#   lane over 2.5 s when its gap to a stopped car falls below 85 m, revealing the car: onset
#   t = 4.0 s at 65 m (TTC 2.6 s); a take-over at 5.0 s (40 m, 1.0 s late) collides. As
#   un_r157's cut_out (4.5_1), at 90 km/h instead of 60.
# Where the lead keeps the ego's speed until its manoeuvre, it drives slightly faster here (or
# its manoeuvre starts at t = 0): at the very same speed the ego's action noise alone makes it
# close on the lead at a huge but finite TTC, and the onset would be noise's, not the hazard's.
family: tight
source: warnsim tight-but-avoidable cases (ours), cut-in and cut-out as in un_r157.yaml
base:
  sumocfg: protocols.sumocfg
  step_length: 0.1
  duration: 10.0
  lane_width: 3.2
  vehicle_types:
    ego: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 2.0, decel: 9.0, emergency_decel: 9.0,
          tau: 1.5, delta: 4.0}
    car: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 2.0, decel: 9.0,
          emergency_decel: 9.0, tau: 1.5, delta: 4.0}
  ego: {speed: 25.0, lane: 0, position: 150.0, vtype: ego}
  dangerous: {speed: 25.0, lane: 0, d_gap: 25.0, vtype: car, manoeuvres: []}
cases:
  cut_in_18:
    kind: hazard
    description: a car 10 m/s slower cuts in 25 m ahead at 90 km/h; in the path at 19 m
    set:
      dangerous.speed: 15.0
      dangerous.lane: 1
      dangerous.d_gap: 25.0
      dangerous.manoeuvres: [{type: cut_in, start: 1.3, duration: 2.5}]
    pass: {no_collision: true}
  cut_in_22:
    kind: hazard
    description: a car 10 m/s slower cuts in 29 m ahead at 90 km/h; in the path at 23 m
    set:
      dangerous.speed: 15.0
      dangerous.lane: 1
      dangerous.d_gap: 29.0
      dangerous.manoeuvres: [{type: cut_in, start: 1.3, duration: 2.5}]
    pass: {no_collision: true}
  cut_in_8ms:
    kind: hazard
    description: a car 8 m/s slower cuts in 23 m ahead at 90 km/h; in the path at 18 m
    set:
      dangerous.speed: 17.0
      dangerous.lane: 1
      dangerous.d_gap: 23.0
      dangerous.manoeuvres: [{type: cut_in, start: 1.3, duration: 2.5}]
    pass: {no_collision: true}
  lead_accelerates_then_stops:
    kind: hazard
    description: the lead 25 m ahead at 90 km/h accelerates at 1.5 m/s^2 for 3 s, then stops at 7 m/s^2
    set:
      dangerous.manoeuvres:
        - {type: accelerate, start: 0.0, target_speed: 29.5, accel: 1.5}
        - {type: stop, decel: 7.0}
    pass: {no_collision: true}
  lead_brakes_close:
    kind: hazard
    description: at 80 km/h the lead 13.3 m (0.6 s) ahead brakes at 4 m/s^2 to a stop at 1 s
    set:
      ego.speed: 22.222
      dangerous.speed: 22.5
      dangerous.d_gap: 13.333
      dangerous.manoeuvres: [{type: stop, start: 1.0, decel: 4.0}]
    pass: {no_collision: true}
  cut_out_reveal:
    kind: hazard
    description: at 90 km/h the lead cuts out 85 m before a stopped car, revealing it 65 m ahead
    set:
      dangerous.speed: 25.5
      dangerous.manoeuvres:
        - {type: cut_out, to_lane: 1, duration: 2.5, trigger: {gap_below: 85.0, to: obstacle}}
      scripted: [{id: obstacle, lane: 0, offset: 170.0, speed: 0.0, vtype: car}]
    pass: {no_collision: true}
