# Sources of every value of production.yaml, key by key (dotted: radar.range_max ...).
# confidence: read = seen in the source's text (or a primary record of it); secondary = through
# another text (a survey table, a distributor's page, a press report, a forum quoting the
# maker); derived = computed from a read figure (the note gives the arithmetic); assumed = no
# source found (the note says why the value is what it is). A datasheet "accuracy" is taken as
# one standard deviation throughout (an assumption: datasheets do not say). Full references:
# docs/perception.md, "Sensor presets: production". Not read anywhere (so not used): the detection-range and
# lateral-coverage clauses of ISO 15623 (only its scope and table of contents were reachable)
# and a manufacturer's own ARS 408 / ARS 430 / ARS 540 datasheet.
radar.enabled:
  value: true
  source: 'the preset''s design'
  confidence: read
  note: a forward radar and a forward camera, fused, as on current FCW/AEB cars
radar.range_max:
  value: 160.0
  source: Bosch mid-range radar (MRR), front version; press reports
  confidence: secondary
  note: >-
    "when installed in the front of the vehicle, the new sensor has a range of up to 160m"
    (press text quoted at http://ftp.team.net/html/spridgets/2011-09/msg01022.html); "la
    version frontal alcanza los 160 metros" (https://portalautomotriz.com/node/124096); a
    Tesla owners' forum quotes Tesla's front radar as 160 m
    (https://forums.tesla.com/fr_CH/node/170949). Premium long-range radars reach 250 m
    (Bosch LRR3, Continental ARS30x: de Ponte Mueller 2017, Table via
    https://issuhub.com/view/index?id=23960&pageIndex=14; ARS 408-21 "up to 250m" in the
    nuScenes sensor list, repository lkk688/mytutorial docs/source/nuscenes.rst), an older
    ACC radar only 100 m (2007 Acura RL service manual, URL under radar.fov). The
    mass-market mid-range class is taken.
radar.fov:
  value: 20.0
  source: de Ponte Mueller 2017 (Sensors 17(2):271), Table "state of the art RADAR sensor specifications"
  confidence: secondary
  note: >-
    azimuth +-15 deg (Bosch LRR3), +-10 deg (Delphi ESR), +-8.5 deg (Continental ARS30x),
    read in the table as reproduced at https://issuhub.com/view/index?id=23960&pageIndex=14
    ("Source: de Ponte Mueller, 2017"); the 2007 Acura RL ACC radar covers 16 deg horizontally
    (service manual page,
    https://lemon.leoquadpod.com/Acura/2007/RL/Repair%20and%20Diagnosis%20%28Single%20Page%29/Accessories%20%26%20Equipment/Cruise%20Control%20Systems/Adaptive%20Cruise%20Control%20System/System%20Description/Millimeter%20Wave%20Radar%20Unit/Basic%20distance%20function/). 20 deg = the Delphi ESR's +-10, mid-range of these. The Bosch MRR's front
    "detection angle of 45" (ftp.team.net, above) holds at short range only; close cut-ins are
    left to the camera's 52 deg.
radar.occlusion:
  value: true
  source: 'Tesla, "Upgrading Autopilot: Seeing the World in Radar" (2016 blog post)'
  confidence: secondary
  note: >-
    a vehicle ahead of the lead is hidden from a direct line of sight, but the radar can
    "bounce the radar signal under a vehicle in front - using the radar pulse signature and
    photon time of flight to distinguish the signal" (the post's opening reproduced at
    https://electrek.co/2016/09/11/tesla-autopilot-radar-processing-v8-update/; this sentence read as quoted at
    https://www.startupworld.com/news/technology-news/telsas-new-autopilot-can-see-what-human-driver-cannot/),
    hence occlusion on with p_detect_occluded > 0 (unlike the camera)
radar.p_detect_occluded:
  value: 0.3
  source: none
  confidence: assumed
  note: >-
    no rate for the under-the-lead return was found; Tesla (above) and owners (forum post,
    https://forums.tesla.com/fr_CH/node/170949: the car braked for a car two ahead) show it
    works at times, not always; 0.3 per cycle is a guess well below p_detect (a weaker,
    multipath return that depends on the lead's ground clearance)
radar.sigma_range:
  value: 0.1
  source: de Ponte Mueller 2017, Table (Bosch LRR3)
  confidence: secondary
  note: >-
    Bosch LRR3 accuracy 0.1 m, 0.12 m/s, cycle 80 ms (table reproduced at
    https://issuhub.com/view/index?id=23960&pageIndex=14); taken as 1 sigma
radar.sigma_range_frac:
  value: 0.0
  source: de Ponte Mueller 2017, Table
  confidence: assumed
  note: >-
    an FMCW radar's range error is set by its bandwidth, not the range (LRR3: 0.1 m flat);
    the same table gives Continental ARS30x "1.5 %" and SMS UMRR "2.5 %", a much worse
    proportional figure, kept out of the preset (0.015 is the pessimistic sensitivity value)
radar.sigma_range_rate:
  value: 0.12
  source: de Ponte Mueller 2017, Table (Bosch LRR3, Delphi ESR)
  confidence: secondary
  note: >-
    0.12 m/s for the LRR3 and the ESR, 0.14 m/s for the ARS30x (table, above); the ARS 408-21
    is listed with "+-0.1 km/h vel. accuracy" (0.03 m/s) in the nuScenes-derived sensor list
    of repository leoneto98/site sensors.md
radar.sigma_lateral:
  value: 0.3
  source: de Ponte Mueller 2017, Table (Continental ARS30x angle accuracy 0.1 deg)
  confidence: derived
  note: >-
    0.1 deg x 160 m (range_max) = 0.28 m, rounded to 0.3 (0.17 m at 100 m; the model's
    lateral sigma is constant, so the far value is kept). openpilot weighs the radar's
    lateral offset double when clustering "since radar is inaccurate in this dimension"
    (commaai/openpilot selfdrive/controls/radard.py, get_key_for_cluster)
radar.latency:
  value: 0.1
  source: openpilot / opendbc car parameters (commaai/opendbc, commit 7343a66d)
  confidence: read
  note: >-
    opendbc/car/honda/interface.py sets radarDelay = 0.1 (s); opendbc/car/ford/interface.py
    sets 0.06 for the Delphi MRR ("average of 33.3 Hz radar timestep / 4 scan modes = 60 ms
    ... CAN_DET_TIME_SINCE_MEAS reports 61.3 ms"); opendbc/car/car.capnp: radarTimeStep 0.05,
    "20Hz is very standard"; the survey's cycle times are 50-80 ms (ESR, ARS30x, LRR3). One
    0.1 s step (the model's latency is a multiple of the step)
radar.p_detect:
  value: 0.95
  source: none
  confidence: assumed
  note: >-
    no measured per-cycle detection probability of a car inside a production radar's field
    was found. A 1996 NHTSA specification for lane-change/backing sensors asks for a
    probability of detection above 99 % (secondary: catalogue summary at
    https://drivingresearch.pages.dev/catalog/nhtsa-1996-development_of_performance_spe/);
    a car's radar cross-section fluctuates, so 0.95 per 0.1 s cycle is kept below that spec
radar.false_rate:
  value: 0.003
  source: Delphi patent US 6,404,328; Tesla 2016; openpilot radard.py; ISO 15622:2018 scope
  confidence: assumed
  note: >-
    stationary clutter is the known false-target source: overhead signs and bridges (Tesla:
    the fleet notes "the position of road signs, bridges and other stationary objects" to
    whitelist them, https://www.forcegt.com/news/tesla-updates-autopilot-seeing-the-world-in-radar/),
    which radars reject, e.g. by the amplitude slope over range of an overhead object
    (https://patents.justia.com/patent/6404328); openpilot keeps a radar track only when it
    matches the camera's lead because "stationary radar points can be false positives"
    (commaai/openpilot selfdrive/controls/radard.py at 01aee777, match_vision_to_track); ISO 15622 ACC "is not required to react to stationary
    or slow moving objects" (ISO 15622:2018 scope, https://knowledge.bsigroup.com/products/intelligent-transport-systems-adaptive-cruise-control-systems-performance-requirements-and-test-procedures?version=standard). No
    rate was found (the ACAS FOT abstract reports FCW false alarms and "numerous methods for reducing" them,
    no rate, https://fid-move.tib.eu/en/search/id/ntis:4f068cbdddd58673c34a292b510dc08e2f6e10e8/Automotive-Collision-Avoidance-System-Field-Operational). Value = an assumed overhead structure per km at 30 m/s (0.03 /s) of which an
    assumed 10 % survives the radar's own rejection: one false in-lane target per ~5.5 min
radar.false_duration:
  value: 0.5
  source: none
  confidence: assumed
  note: >-
    a few radar cycles: Tesla's radar "snapshots ... every tenth of a second" are compared
    over "several contiguous frames" before an object is believed (forcegt.com, above), and an
    overhead return fades as it is approached (patent 6,404,328); the spec's default kept
camera.enabled:
  value: true
  source: 'the preset''s design'
  confidence: read
  note: the forward camera of the fused pair
camera.range_max:
  value: 150.0
  source: Tesla Autopilot hardware description, main forward camera
  confidence: secondary
  note: >-
    main forward camera "150m (~492 ft.)", narrow 250 m, wide 60 m (table at
    https://scottontechnology.com/tag/nvidia; the same 150 m main / 250 m long / 60 m wide in
    a Nikkei report quoted at https://fate.5ch.net/test/read.cgi/auto/1540481167/901)
camera.fov:
  value: 52.0
  source: 'Mobileye EyeQ3 forward camera, distributor''s data sheet'
  confidence: secondary
  note: >-
    horizontal 52 deg, vertical 39 deg, 1280 x 960 px
    (https://m.testmart.cn/shop/technical/671381917.html); the Tesla main camera is listed as
    "assumed ~50 degree" (scottontechnology.com, above)
camera.occlusion:
  value: true
  source: 'the model''s rule'
  confidence: read
  note: a camera cannot see through the vehicle ahead (Tesla 2016 - "opaque to both vision and radar")
camera.p_detect_occluded:
  value: 0.0
  source: 'the model''s rule'
  confidence: read
  note: the spec requires 0 for the camera when occlusion is on
camera.sigma_range:
  value: 0.0
  source: Stein, Mano & Shashua 2003
  confidence: derived
  note: >-
    the monocular range error has no floor worth modelling (it grows with range squared, see
    sigma_range_frac); all of it is carried by the fraction
camera.sigma_range_frac:
  value: 0.075
  source: Stein, Mano & Shashua 2003, IEEE Intelligent Vehicles Symposium, pp. 120-125
  confidence: derived
  note: >-
    paper read at https://wenku.csdn.net/doc/7scxogvt4j (abstract, geometry Z = fH/y); its
    accuracy figures through https://www.allpcb.com/es-ES/allelectrohub/monocular-vision-methods-for-vehicle-distance-estimation
    ("at 90 m the error is about 10%, and at 44 m the error is about 5%", secondary). Relative
    error ~ Z, so a linear fraction fits one range only: 0.075 is the paper's error at 67.5 m,
    within x1.5 of it over 45-90 m (optimistic beyond, pessimistic nearer). A distributor's
    own test gives 5-10 % for EyeQ4 (testmart.cn, above)
camera.sigma_range_rate:
  value: 1.0
  source: Stein, Mano & Shashua 2003 (method); EyeQ3 optics (testmart.cn)
  confidence: derived
  note: >-
    range rate from the scale change of the image (the paper's approach; Mobileye FCW uses
    "change of the image size of the target (scale change)",
    http://www.mobileye.com/technology/applications/vehicle-detection/forward-colision-warning/).
    f = 640 px / tan 26 deg = 1312 px (52 deg over 1280 px); a 1.8 m wide car at 60 m is 39 px
    wide; an assumed 0.5 px width error on each of two frames 1 s apart gives a scale-rate
    error of 0.018 /s, x 60 m = 1.1 m/s, rounded to 1.0 (0.6 m/s at 45 m, 2.4 m/s at 90 m: it
    grows with range squared, the model's is constant)
camera.sigma_lateral:
  value: 0.1
  source: EyeQ3 optics (testmart.cn)
  confidence: derived
  note: >-
    an assumed 2 px error of the box centre x 60 m / 1312 px = 0.09 m, rounded to 0.1 (a
    camera measures bearing well, unlike range)
camera.latency:
  value: 0.1
  source: 'openpilot pull requests #24335 and #37724 (github.com/commaai/openpilot)'
  confidence: derived
  note: >-
    #24335 (sshane, 2022): "when we get a frame from camerad, modelV2 is 0.05-0.1 seconds
    behind"; #37724 (2026): "timestampEof is 50ms behind on average" and "the model preds are
    up to 100ms behind". The pipeline is 0.1-0.15 s; one 0.1 s step (0.2 s is the
    pessimistic sensitivity value)
camera.p_detect:
  value: 0.9
  source: none
  confidence: assumed
  note: >-
    no per-frame detection rate of a production camera was found; vision leads are dropped
    at times (openpilot issue #22049, "Model failed to identify apparent lead"; the Kia Sonet
    owner's manual lists cases the front camera misses, https://www.easymanua.ls/kia/sonet-2024/manual?p=242). Below the radar's 0.95
camera.false_rate:
  value: 0.001
  source: Consumer Reports 2014-model FCW survey (qualitative)
  confidence: assumed
  note: >-
    "False alerts can happen for a variety of reasons, including harsh sunlight, wet or snowy
    conditions, or even confusing shadows"
    (https://www.consumerreports.org/car-safety/forward-collision-warning-systems-are-not-all-created-equal/);
    no rate was found: one in-lane ghost per ~17 min, a third of the radar's (a camera sees
    no overhead-sign clutter)
camera.false_duration:
  value: 0.3
  source: none
  confidence: assumed
  note: a shadow or glare ghost lasts a few frames; shorter than the radar's clutter
tracker.confirm:
  value: 3
  source: radar tracker track initiation, "M-of-N rule" (radartutorial.eu; liquisearch copy of Wikipedia "Radar tracker")
  confidence: secondary
  note: >-
    "at least M plots must have been associated with the tentative track - with M=3 and N=5
    being typical values" (https://l.xif.fr/files/elec/radar/radartutorial-eu.save/10.processing/sp22.en.html;
    http://www.liquisearch.com/radar_tracker/track_initiation); the model counts detections in
    a row, so M = 3 (0.3 s). MATLAB's trackHistoryLogic examples use [2 3]
    (https://mathworks.com/help/radar/ref/trackhistorylogic.checkconfirmation.html)
tracker.coast:
  value: 3
  source: MATLAB trackHistoryLogic (documentation example); Toyota radar interface in opendbc
  confidence: assumed
  note: >-
    no production coasting time was found; MATLAB's example deletes a track at 4 misses in 5
    ("DeletionThreshold',[4 5]",
    https://ww2.mathworks.cn/help/fusion/ref/trackhistorylogic.checkdeletion.html), i.e. 3
    cycles coasted; opendbc's Toyota radar interface keeps a point through misses while its
    valid counter is above 0 (opendbc/car/toyota/radar_interface.py, valid_cnt)
tracker.jerk_sigma:
  value: 1.0
  source: design value of warnsim's tracker (IMM filter, Blom & Bar-Shalom, IEEE Trans. Automatic Control 33(8):780-783, 1988; Bar-Shalom, Li & Kirubarajan, "Estimation with Applications to Tracking and Navigation", Wiley 2001, sec. 11.6)
  confidence: derived
  note: >-
    no production tracker publishes its process noise. The quiet model's white jerk, with the
    manoeuvre model's 20 m/s^3 and a switch of 0.01 per step, chosen for the trade-off
    measured with this preset's noise in tests/test_tracker.py (a lead holding 20 m/s, then
    braking at 6 m/s^2; 20 seeds): the holding lead's acceleration SD 0.15 m/s^2 (under a
    third of the causal predictor's accel_sigma, 0.5), the brake half reported 0.25 s and
    90 % reported 0.30 s after its onset (0.1 s of it the latency). A single Kalman filter
    gets one or the other: white jerk 3 m/s^3 0.25 m/s^2 with 0.41 s and 0.64 s; 10 m/s^3
    0.62 m/s^2 with 0.28 s and 0.41 s. openpilot runs its own speed/acceleration Kalman filter
    on the radar's tracks (selfdrive/controls/radard.py, KF1D).
tracker.manoeuvre_jerk_sigma:
  value: 20.0
  source: design value of warnsim's tracker (as tracker.jerk_sigma)
  confidence: derived
  note: >-
    the manoeuvre model follows a brake's onset within a step or two: emergency braking
    builds up at 10-30 m/s^3 (UN R157's reference driver model ramps at 12.65 m/s^3, AEB
    systems faster); see tracker.jerk_sigma for the measured trade-off.
tracker.manoeuvre_switch:
  value: 0.01
  source: design value of warnsim's tracker (as tracker.jerk_sigma)
  confidence: derived
  note: >-
    per 0.1 s step: a manoeuvre begins about once in 10 s of following; 0.02 raises the SD of
    a steady target's acceleration from 0.15 to 0.19 m/s^2 for no quicker response (0.24 s
    and 0.30 s; measured as for tracker.jerk_sigma).
tracker.lateral_sigma:
  value: 0.5
  source: design value of warnsim's tracker (white-acceleration Kalman filter, Bar-Shalom, Li & Kirubarajan 2001, sec. 6.3)
  confidence: derived
  note: >-
    a lane change's lateral acceleration peaks at about 0.5-1 m/s^2; with this preset's
    lateral noise a target 30 m ahead holding its lane shows a lateral-speed SD of 0.06 m/s,
    and a step to 1 m/s of lateral speed is half reported 0.7 s after it (0.1 s of it the
    latency; measured by hand as in tests/test_tracker.py, 20 seeds).
