# The `literature` driver preset: `--set driver.preset=literature` (or `driver: {preset:
# literature}` in a configuration; `truth.driver.preset` for the simulated drivers alone).
# Every value here has its source, or the word "assumed", in literature.sources.yaml beside
# this file (a test checks the two agree). Keys left out keep the defaults (the paper's).
driver:
  # Reaction after a warning is noticed: 100-Car naturalistic data, rear-ended drivers,
  # 0.90 s (SD 0.15) (Belkadi & Campbell 2017); truncation assumed.
  T_D: {dist: normal, mean: 0.9, std: 0.15, low: 0.5, high: 1.5}
  T_R: 1.0
  # Deliberate braking: mean 0.50 g (SD 0.27) (Belkadi & Campbell 2017), per driver, within
  # the comfortable 2 m/s^2 (Treiber) and the 9 m/s^2 vehicle limit.
  a_decelerate: -4.9
  brake_decel: {dist: normal, mean: 4.9, std: 2.65, low: 2.0, high: 9.0}
  # Braking builds up: moderate in the first 0.3 s (Ising et al. 2012); the UN R157
  # reference driver's 12.65 m/s^3.
  jerk_max: 12.65
  # Attentive car following without the IDM's over-reaction (Kesting, Treiber & Helbing 2010).
  car_following: idm_cah
  cah_coolness: 0.99
  non_responder_share: 0.0
  action_noise_sigma: 0.1
  likelihood_sigma: 0.3
transition:
  BLIND:
    none: {BLIND: 1.0}
    text: {BLIND: 0.6, DELAY(BLIND->SAFE): 0.4}
    voice: {BLIND: 0.25, DELAY(BLIND->SAFE): 0.65, DELAY(BLIND->BRAKE): 0.10}
    alarm: {BLIND: 0.05, DELAY(BLIND->SAFE): 0.55, DELAY(BLIND->BRAKE): 0.40}
    takeover: {BRAKE: 1.0}
  SAFE:
    none: {SAFE: 1.0}
    text: {SAFE: 1.0}
    voice: {SAFE: 0.9, DELAY(SAFE->BRAKE): 0.1}
    # About one third of false-positive alerts produced brief, mild braking (Tijerina 2001).
    alarm: {SAFE: 0.67, DELAY(SAFE->BRAKE): 0.33}
    takeover: {BRAKE: 1.0}
