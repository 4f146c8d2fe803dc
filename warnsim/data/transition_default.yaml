# Behaviour transition T(mode, w): the probability that a driver in the row's mode is in the
# target mode right after warning w (paper section III-B).
#
# ILLUSTRATIVE NUMBERS. No published study separates the response to text, voice and alarm
# warnings (see docs/defaults.md, "Sources"). The table encodes only the orderings the literature
# supports: a more salient warning is noticed more often (Lee et al. 2002; Scott & Gray 2008:
# visual slowest), and a startled, attentive driver sometimes brakes reflexively
# (Wu & Boyle 2021, cited by the paper for pi_brake). Replace it with fitted numbers when a
# study gives them.
#
# Rules the loader enforces: every row sums to 1; takeover sends every mode to BRAKE at once;
# none leaves every mode UNCHANGED; a warning never turns BRAKE into SAFE; a warning never
# makes a SAFE driver blind. DELAY targets start a fresh T_D clock, BRAKE a fresh T_R clock.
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
  alarm: {SAFE: 0.6, DELAY(SAFE->BRAKE): 0.4}
  takeover: {BRAKE: 1.0}
BRAKE:
  none: {UNCHANGED: 1.0}
  text: {UNCHANGED: 1.0}
  voice: {UNCHANGED: 1.0}
  alarm: {UNCHANGED: 1.0}
  takeover: {BRAKE: 1.0}
DELAY:
  none: {UNCHANGED: 1.0}
  text: {UNCHANGED: 1.0}
  voice: {UNCHANGED: 1.0}
  alarm: {UNCHANGED: 1.0}
  takeover: {BRAKE: 1.0}
