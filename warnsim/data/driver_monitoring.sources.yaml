# Sources of every default of the `driver_monitoring` configuration section, key by key
# (dotted under driver_monitoring: p_eyes_on.safe ...). confidence: read = seen in the
# source's text (here: its abstract); derived = computed from a read figure (the note gives
# how); assumed = no source found (the note says why the value is what it is). Summary and
# references: docs/perception.md, "Driver monitoring".
enabled:
  value: false
  source: warnsim's own assumption
  confidence: read
  note: off by default, so every committed result is unchanged; the camera is a switch
p_eyes_on.safe:
  value: 0.8
  source: >-
    Morando, Victor & Dozza 2019, "A Bayesian reference model for visual time-sharing behavior
    in manual and automated naturalistic driving", IEEE T-ITS 21(2):803-814
  confidence: read
  note: >-
    "the percentage of time that glances fell on-path (PRC) was greater for all routine
    driving (~80%)" (abstract, https://www.saferresearch.com/library/bayesian-reference-model-visual-time-sharing-behavior-manual-and-automated-naturalistic);
    naturalistic eye-tracking data. An attentive driver looks away a fifth of the time.
p_eyes_on.blind:
  value: 0.5
  source: Morando, Victor & Dozza 2019 (as p_eyes_on.safe)
  confidence: read
  note: >-
    "... than for VTS sequences (~50%)" (same abstract); visual time-sharing "characterizes an
    inattentive driver". The paper's BLIND driver (other agents masked out) is taken as such a
    driver: one who still looks at the road half the time, between glances at a phone.
p_eyes_on.brake:
  value: 0.8
  source: assumed
  confidence: assumed
  note: >-
    no source separates a braking driver's gaze; a driver who brakes has noticed the hazard,
    so as SAFE. The acceleration tells BRAKE from SAFE in any case.
accuracy:
  value: 0.93
  source: >-
    Vora, Rangesh & Trivedi 2017, "On generalizing driver gaze zone estimation using
    convolutional neural networks", IEEE IV 2017; Dari, Kadrileev & Huellermeier, "A neural
    network-based driver gaze classification system with vehicle signals" (BMW)
  confidence: derived
  note: >-
    "Our best performing model achieves an accuracy of 93.36%" on unseen drivers in
    naturalistic driving (Vora, abstract, https://fdocuments.net/document/on-generalizing-driver-gaze-zone-estimation-using-cvrrucsdedu2017iv2017-voratrivedi-on.html);
    "an accuracy of 92.3%" (Dari, abstract, https://fdocuments.net/document/a-neural-network-based-driver-gaze-classication-system-.html).
    Both are multi-zone accuracies (several gaze regions), so the binary on-road / off-road
    accuracy is at least about that: 0.93 taken for both directions (no source gives on and
    off apart). A production DMS (Seeing Machines, Smart Eye) publishes no accuracy figure.
latency:
  value: 0.1
  source: assumed
  confidence: assumed
  note: >-
    driver cameras run at 30-80 frames/s (an FPGA gaze detector: 80 fps, 92% detection,
    https://discovery.researcher.life/article/high-speed-gaze-detection-using-a-single-fpga-for-driver-assistance-systems/3440daf3dd9d3eadacdb3b442eb1f584);
    a gaze class filtered over a few frames and sent on the vehicle bus is taken to arrive
    within one 0.1 s step. No production system's latency was found.
dropout:
  value: 0.05
  source: assumed
  confidence: assumed
  note: >-
    production DMS outputs have an "unknown" state for a driver who "cannot be tracked"
    (GM Driver Monitoring System outputs: On Road, Off Road, ..., Unknown; service manual page,
    https://lemon-manuals.org.ua/GMC/2022/Hummer%20EV/Repair%20and%20Diagnosis%20%28Single%20Page%29/Accessories%20%26%20Equipment/Drivers%20Assistance%20Systems%20-%20ADAS/Driver%20Monitoring%20System/Description%20and%20Operation/Driver%20Monitoring%20System%20Outputs/);
    how often was not found: one step in twenty is assumed (sunglasses, a hand before the
    face, a head turned beyond the camera's view).
