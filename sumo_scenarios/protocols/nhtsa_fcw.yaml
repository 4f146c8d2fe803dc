# NHTSA Forward Collision Warning System Confirmation Test (Office of Crash Avoidance
# Standards, February 2013; the NCAP FCW test since model year 2011): three rear-end scenarios
# at 45 mph (72.4 km/h), each passed when the FCW alert comes at or before a given
# time-to-collision (in at least 5 of 7 trials there; here per driver):
# - Test 1, lead vehicle stopped (LVS): alert at TTC >= 2.1 s;
# - Test 2, lead vehicle decelerating (LVD): both at 45 mph, 30 m (98.4 ft) apart, the lead
#   brakes at 0.3 g: alert at TTC >= 2.4 s;
# - Test 3, lead vehicle moving slower (LVM): the lead at 20 mph (32.2 km/h): alert at
#   TTC >= 2.0 s.
# Confidence: the 2.1 s of LVS is read (racelogic's FCW test manual quotes it); the LVD and LVM
# speeds, headway, deceleration and TTCs are secondary (Forkenbrock & O'Hara 2009, ESV paper
# 09-0561, summarises the tests; its full text was not read here). Start distances are ours
# (5 s TTC at t = 0), and the LVD brake begins 1 s in and runs to a stop. A warning system
# here also has to avoid the collision with the driver it warns, so no_collision is a
# criterion too.
family: nhtsa_fcw
source: NHTSA Forward Collision Warning System Confirmation Test (2013)
base:
  sumocfg: protocols.sumocfg
  step_length: 0.1
  duration: 10.0
  lane_width: 3.2
  vehicle_types:
    ego: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 2.0, decel: 9.0, emergency_decel: 9.0,
          tau: 1.5, delta: 4.0}
    pov: {length: 5.0, width: 1.8, min_gap: 2.0, accel: 1.0, decel: 9.0, emergency_decel: 9.0,
          tau: 1.5, delta: 4.0}
  ego: {speed: 20.117, lane: 0, position: 150.0, vtype: ego}
  dangerous: {speed: 0.0, lane: 0, d_gap: 100.584, vtype: pov, manoeuvres: []}
cases:
  lvs:
    kind: hazard
    description: lead vehicle stopped, SV 45 mph, 5 s TTC at t = 0
    pass: {no_collision: true, first_warning_ttc_min: 2.1}
  lvd:
    kind: hazard
    description: both at 45 mph, 30 m apart, the lead brakes at 0.3 g (2.94 m/s^2) at 1 s
    set:
      dangerous.speed: 20.117
      dangerous.d_gap: 30.0
      dangerous.manoeuvres: [{type: stop, start: 1.0, decel: 2.942}]
    pass: {no_collision: true, first_warning_ttc_min: 2.4}
  lvm:
    kind: hazard
    description: lead at 20 mph, SV 45 mph, 5 s TTC at t = 0
    set: {dangerous.speed: 8.941, dangerous.d_gap: 55.88}
    pass: {no_collision: true, first_warning_ttc_min: 2.0}
