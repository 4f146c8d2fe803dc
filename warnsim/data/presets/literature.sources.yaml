# Sources of every value of literature.yaml, key by key (a transition entry by row.warning).
# confidence: read = seen in the source's text or abstract record; secondary = through
# another source; derived = computed from a read figure; assumed = no source found (the
# note says why the value is what it is). Full references: docs/defaults.md, "References".
driver.T_D:
  value: {dist: normal, mean: 0.9, std: 0.15, low: 0.5, high: 1.5}
  source: Belkadi & Campbell 2017 (HFES proceedings), 100-Car naturalistic study
  confidence: read
  note: >-
    reaction 0.90 s (SD 0.15) of drivers who were rear-ended; the truncation to 0.5-1.5 s is
    assumed (Green 2000: 0.70-0.75 s fully expected, ~1.5 s surprise). No study separates the
    reaction to a text, a voice and a tone warning (none was found), so one
    distribution serves every warning; a secondary task slows an auditory one by 148-221 ms
    (Mohebbi, Gray & Tan 2009), which the robustness sweep covers with slower populations.
driver.T_R:
  value: 1.0
  source: none
  confidence: assumed
  note: >-
    how long a braking response lasts before the driver follows again; false-alarm braking is
    "brief" (Tijerina 2001, no duration given); the paper's design value is kept
driver.a_decelerate:
  value: -4.9
  source: Belkadi & Campbell 2017
  confidence: read
  note: mean deceleration 0.50 g of rear-ended drivers in the 100-Car study (the models' BRAKE)
driver.brake_decel:
  value: {dist: normal, mean: 4.9, std: 2.65, low: 2.0, high: 9.0}
  source: Belkadi & Campbell 2017
  confidence: read
  note: >-
    0.50 g (SD 0.27 g = 2.65 m/s^2) per driver; truncated below at the comfortable
    deceleration 2 m/s^2 (Treiber) and above at the 9 m/s^2 vehicle limit (assumed bounds).
    Test-track peaks for an unexpected object, 6.9-9.1 m/s^2 (Fambro et al.), lie inside.
driver.jerk_max:
  value: 12.65
  source: UN R157 reference driver (as coded in ec-jrc/JRC-FSM); Ising et al. 2012
  confidence: read
  note: >-
    the reference driver reaches its deceleration with 12.65 m/s^3; with it a brake response
    is at most 3.8 m/s^2 after 0.3 s, consistent with the moderate first 0.3 s that Ising et
    al. 2012 report (who often saw more than 1 s to full deceleration)
driver.car_following:
  value: idm_cah
  source: Kesting, Treiber & Helbing 2010, Phil. Trans. R. Soc. A 368, 4585-4605
  confidence: read
  note: >-
    the IDM with the constant-acceleration heuristic, proposed by the IDM's authors because
    the IDM over-reacts when a gap shrinks suddenly (equations as in MovSim's ACC model)
driver.cah_coolness:
  value: 0.99
  source: Kesting, Treiber & Helbing 2010
  confidence: read
  note: the coolness factor c of the paper's ACC model
driver.non_responder_share:
  value: 0.0
  source: none
  confidence: assumed
  note: >-
    no study giving the share of drivers who miss every warning was found; the robustness sweep varies it
driver.action_noise_sigma:
  value: 0.1
  source: none
  confidence: assumed
  note: the paper's design value
driver.likelihood_sigma:
  value: 0.3
  source: none
  confidence: assumed
  note: the estimator's design value (wider than the noise, for model error)
transition.BLIND.none:
  value: {BLIND: 1.0}
  source: the model's rule
  confidence: read
  note: no warning leaves the mode unchanged (paper III-B)
transition.BLIND.text:
  value: {BLIND: 0.6, DELAY(BLIND->SAFE): 0.4}
  source: none
  confidence: assumed
  note: >-
    only the ordering is sourced: a more salient warning is noticed more often, visual the
    slowest (Scott & Gray 2008; Lee et al. 2002); no share of distracted drivers missing a
    visual-only warning was found
transition.BLIND.voice:
  value: {BLIND: 0.25, DELAY(BLIND->SAFE): 0.65, DELAY(BLIND->BRAKE): 0.10}
  source: none
  confidence: assumed
  note: >-
    ordering as for text; only medium-urgency spoken alarms reduced crashes significantly
    (Baldwin & May 2011), no notice rate given
transition.BLIND.alarm:
  value: {BLIND: 0.05, DELAY(BLIND->SAFE): 0.55, DELAY(BLIND->BRAKE): 0.40}
  source: Lee, McGehee, Brown & Reyes 2002; Fagerlönn 2011
  confidence: assumed
  note: >-
    an early warning cut collisions of distracted drivers by 80.7 % (Lee et al. 2002), so
    nearly all notice it; a high-urgency alarm causes harder braking (Fagerlönn 2011); the
    split between braking at once and following is assumed
transition.BLIND.takeover:
  value: {BRAKE: 1.0}
  source: the model's rule
  confidence: read
  note: a take-over brakes at once (with takeover.model aeb the system brakes instead)
transition.SAFE.none:
  value: {SAFE: 1.0}
  source: the model's rule
  confidence: read
  note: no warning leaves the mode unchanged
transition.SAFE.text:
  value: {SAFE: 1.0}
  source: none
  confidence: assumed
  note: a text message does not startle an attentive driver
transition.SAFE.voice:
  value: {SAFE: 0.9, DELAY(SAFE->BRAKE): 0.1}
  source: none
  confidence: assumed
  note: >-
    drivers brake to false warnings (TRB 2002 on-road study, paper 02-2274); no rate for a
    voice message was found
transition.SAFE.alarm:
  value: {SAFE: 0.67, DELAY(SAFE->BRAKE): 0.33}
  source: Tijerina 2001 (Driving Assessment), brake-pulse display, N = 6
  confidence: read
  note: about one third of false-positive trials produced brief, mild wrong braking
transition.SAFE.takeover:
  value: {BRAKE: 1.0}
  source: the model's rule
  confidence: read
  note: a take-over brakes at once
takeover_time:
  value: null
  source: Eriksson & Stanton 2017; Zhang et al. 2019
  confidence: read
  note: >-
    not a value of the preset: take-over requests of automated driving take a median 4.56 s
    (range 1.97-25.75 s, Eriksson & Stanton 2017), far too long to avoid a forward collision
    5 s ahead, which is why a take-over here is the system's own braking (takeover.model:
    aeb, the default) rather than a request to the driver
