"""The perception sections: the forward radar and camera, the tracker, and the
driver-monitoring camera."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from warnsim.config.loader import DATA_DIR, ConfigError
from warnsim.config.loader import setting as _f

MAX_SENSOR_LATENCY_S = 2.0
"""Largest ``sensors.<sensor>.latency`` (s): automotive radars and cameras report within
50-300 ms; beyond 2 s an object list is no longer a view of the present."""
MAX_FALSE_RATE = 10.0
"""Largest ``sensors.<sensor>.false_rate`` (false targets per second)."""
MAX_TRACKER_CYCLES = 50
"""Largest ``sensors.tracker.confirm`` and ``sensors.tracker.coast`` (cycles of 0.1 s)."""
MAX_TRACKER_SIGMA = 1000.0
"""Largest ``sensors.tracker.jerk_sigma`` (m/s^3) and ``lateral_sigma`` (m/s^2)."""


class SensorPreset(StrEnum):
    """A set of the sensors' values under a file's own: ``ideal`` the exact scene (the
    dataclasses' own values), ``production`` a production forward radar and camera
    (``warnsim/data/sensors/production.yaml``, sources in ``production.sources.yaml``; the
    default of a configuration, :data:`DEFAULT_SENSOR_PRESET`)."""

    ideal = "ideal"
    production = "production"


@dataclass(frozen=True)
class SensorParams:
    """One forward sensor (the radar): what it detects of the vehicles ahead, and how well.
    The defaults are ideal: every vehicle ahead, exactly, at once."""

    enabled: bool = _f(True, "whether the sensor is fitted (at least one of radar and camera "
                       "must be)")
    range_max: float = _f(math.inf, "detection range to the target's rear bumper, m; .inf: "
                          "unlimited", lo=0.0, lo_open=True, inf=True)
    fov: float = _f(360.0, "full horizontal field of view centred on the ego's heading, deg",
                    lo=0.0, hi=360.0, lo_open=True)
    occlusion: bool = _f(False, "a target whose line of sight from the ego's front centre is "
                         "blocked by a nearer vehicle's rear face is detected with "
                         "p_detect_occluded instead of p_detect")
    p_detect_occluded: float = _f(1.0, "detection probability per cycle of an occluded "
                                  "target (with occlusion)", lo=0.0, hi=1.0)
    sigma_range: float = _f(0.0, "SD of the range noise, m (the SD is sqrt(sigma_range^2 + "
                            "(sigma_range_frac * range)^2))", lo=0.0)
    sigma_range_frac: float = _f(0.0, "SD of the range noise as a fraction of the range",
                                 lo=0.0, hi=1.0)
    sigma_range_rate: float = _f(0.0, "SD of the range-rate noise, m/s", lo=0.0)
    sigma_lateral: float = _f(0.0, "SD of the lateral-position noise, m", lo=0.0)
    latency: float = _f(0.0, "s; a whole multiple of the scenario's step_length: the object "
                        "list at t shows the targets' relative state at t - latency, in the "
                        f"ego's current frame; at most {MAX_SENSOR_LATENCY_S:g} s", lo=0.0,
                        hi=MAX_SENSOR_LATENCY_S)
    p_detect: float = _f(1.0, "detection probability per cycle of a target in range and "
                         "field of view, not occluded", lo=0.0, hi=1.0)
    false_rate: float = _f(0.0, "stationary false targets per second (clutter: an overhead "
                           f"sign, a drain cover) in the ego's lane ahead; at most "
                           f"{MAX_FALSE_RATE:g}", lo=0.0, hi=MAX_FALSE_RATE)
    false_duration: float = _f(0.5, "how long a false target persists, s", lo=0.0, hi=10.0,
                               lo_open=True)


@dataclass(frozen=True)
class CameraParams(SensorParams):
    """The forward camera: the radar's fields; its occlusion is total (``p_detect_occluded``
    must be 0 when ``occlusion`` is true: a camera does not see through a vehicle)."""

    def __post_init__(self) -> None:
        if self.occlusion and self.p_detect_occluded != 0.0:
            raise ConfigError("config", "", "occlusion is true, so p_detect_occluded must be 0 "
                              "(a camera does not see through a vehicle), got "
                              f"{self.p_detect_occluded!r}")


@dataclass(frozen=True)
class TrackerParams:
    """How detections become the tracks the methods see (association by the true vehicle
    id: a perfect associator)."""

    confirm: int = _f(1, "detections in a row before a track is reported", lo=1,
                      hi=MAX_TRACKER_CYCLES)
    coast: int = _f(0, "cycles a confirmed track is held (predicted by its filter) "
                    "without a detection, then dropped", lo=0, hi=MAX_TRACKER_CYCLES)
    jerk_sigma: float = _f(1.0, "SD of the white jerk of the quiet model of a track's "
                           "longitudinal IMM filter (position, speed, acceleration), m/s^3",
                           lo=0.0, lo_open=True, hi=MAX_TRACKER_SIGMA)
    manoeuvre_jerk_sigma: float = _f(20.0, "SD of the white jerk of the IMM filter's "
                                     "manoeuvre model (a brake's onset or end), m/s^3",
                                     lo=0.0, lo_open=True, hi=MAX_TRACKER_SIGMA)
    manoeuvre_switch: float = _f(0.01, "probability per simulation step that a track switches "
                                 "between the IMM filter's quiet and manoeuvre models",
                                 lo=0.0, hi=0.5)
    lateral_sigma: float = _f(0.5, "SD of the white lateral acceleration of a track's lateral "
                              "Kalman filter (position, lateral speed), m/s^2", lo=0.0,
                              lo_open=True, hi=MAX_TRACKER_SIGMA)


@dataclass(frozen=True)
class SensorsParams:
    """What the car can know: a forward radar and a forward camera fused into the object
    list that the methods, the predictors, the baselines and the estimator see. The
    ground-truth driver, SUMO, the take-over and the measures see the true scene.

    ``SensorsParams()`` is the ``ideal`` preset (its fields' own values); a configuration's
    default is the ``production`` preset (:data:`DEFAULT_SENSOR_PRESET`, laid under a file's
    own values by :func:`build_config`)."""

    preset: SensorPreset = _f(SensorPreset.ideal, "values of sensors that this file's own "
                              "override: production (the default: warnsim/data/sensors/"
                              "production.yaml, every number sourced) or ideal (the exact "
                              "scene)")
    radar: SensorParams = _f(SensorParams(), "the forward radar")
    camera: CameraParams = _f(CameraParams(), "the forward camera")
    tracker: TrackerParams = _f(TrackerParams(), "track confirmation and coasting")

    def __post_init__(self) -> None:
        if not (self.radar.enabled or self.camera.enabled):
            raise ConfigError("config", "", "at least one of radar.enabled and camera.enabled "
                              "must be true (with neither the methods would see an empty "
                              "road)")


# --------------------------------------------------------------------------- driver monitoring

DRIVER_MONITORING_SOURCES = DATA_DIR / "driver_monitoring.sources.yaml"
"""Source, confidence and note of every default of the ``driver_monitoring`` section."""


@dataclass(frozen=True)
class EyesOnRoad:
    """P(eyes on the road) per behaviour; a DELAY(b -> a) mode looks like its ``b`` (the
    driver has not yet turned to the hazard). Sources: driver_monitoring.sources.yaml."""

    safe: float = _f(0.8, "an attentive driver: about 80 % of routine driving's glance time "
                          "is on the forward path (Morando, Victor & Dozza 2019)", lo=0.0,
                     hi=1.0)
    blind: float = _f(0.5, "an inattentive driver: about 50 % on path during visual "
                           "time-sharing (Morando, Victor & Dozza 2019)", lo=0.0, hi=1.0)
    brake: float = _f(0.8, "a braking driver, as SAFE (assumed: the driver has noticed)",
                      lo=0.0, hi=1.0)


@dataclass(frozen=True)
class DriverMonitoringParams:
    """A driver-monitoring camera: each simulation step a reading "eyes on road" / "eyes
    off road" / none (a dropout), made from the simulated driver's true mode and used by the
    estimator as a second likelihood beside the ego's acceleration. Off by default (then
    nothing changes)."""

    enabled: bool = _f(False, "whether the car has the camera and the estimator uses it")
    p_eyes_on: EyesOnRoad = _f(EyesOnRoad(), "P(eyes on the road) per behaviour")
    accuracy: float = _f(0.93, "P(the camera classifies the gaze right), on and off alike "
                               "(gaze-zone CNNs: 92-93 %, Vora et al. 2017, Dari et al. 2020)",
                         lo=0.5, hi=1.0)
    latency: float = _f(0.1, "s; a whole multiple of the scenario's step_length: the reading "
                             "at t is of the gaze at t - latency (assumed); at most "
                             f"{MAX_SENSOR_LATENCY_S:g} s", lo=0.0, hi=MAX_SENSOR_LATENCY_S)
    dropout: float = _f(0.05, "probability per step that no reading arrives (face or eyes "
                              "not tracked; assumed)", lo=0.0, hi=1.0)
