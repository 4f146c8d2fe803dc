"""The driver-monitoring camera (``driver_monitoring``): pure numpy, no SUMO.

**What it reports.** Each simulation step one reading: ``True`` (eyes on road), ``False``
(eyes off road) or ``None`` (no reading: a dropout, or the first ``latency`` steps). It is
made from the simulated driver's true mode at the step of capture, in three draws:

1. the gaze: on the road with ``p_eyes_on[b]``, ``b`` the mode's behaviour (a DELAY(b -> a)
   looks like its ``b``: an inattentive driver warned is still looking away until the delay
   is over; a SAFE driver about to brake is looking at the road);
2. the camera's classification: right with ``accuracy``, on and off alike;
3. the dropout: with ``dropout`` no reading arrives.

The reading captured at step ``k`` is reported at ``k + latency / step_length``.

**Assumptions** (``docs/perception.md``, "Driver monitoring"): the gaze is drawn afresh every
0.1 s step, independently of the step before. Real glances last about a second (Morando et
al. 2019), so consecutive readings are correlated and this camera is more informative per
second than a real one of the same accuracy; the estimator, which knows the model exactly,
is consistent with it.

**Random numbers.** One stream of its own, ``SeedSequence([seed, DMS_STREAM])``, apart from
the driver's and the sensors' streams; three uniforms are drawn every step whatever the mode,
so every method of one driver sees the same gaze, classification and dropout draws (common
random numbers), and a disabled camera draws nothing.

**The estimator's side.** :func:`reading_log_likelihood` gives ``log P(reading | mode)`` for
every mode of a :class:`~warnsim.modes.ModeSpace`; a dropout is no evidence. The estimator
applies the reading to its belief about the mode *now*, not ``latency`` earlier: an
approximation that errs only in the ``latency`` steps after a mode change (at the default
0.1 s, one step), kept because a delayed correction would have to carry the belief of
``latency`` steps back.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from warnsim.config import DriverMonitoringParams
from warnsim.modes import Kind, ModeSpace

DMS_STREAM = 0xD35
"""The seed sequence's second word of the camera's stream (apart from every other stream of
the episode's seed)."""


def p_reported_on(params: DriverMonitoringParams) -> np.ndarray:
    """P(reading "on" | behaviour), in the order SAFE, BLIND, BRAKE."""
    p = params.p_eyes_on
    on = np.array([p.safe, p.blind, p.brake])
    acc = params.accuracy
    return on * acc + (1.0 - on) * (1.0 - acc)


def reading_log_likelihood(params: DriverMonitoringParams, space: ModeSpace) -> np.ndarray:
    """``(2, n)``: row 0 ``log P(off | mode)``, row 1 ``log P(on | mode)``, for the modes of
    ``space`` (``-inf`` where a probability is 0: then the estimator's fallback applies)."""
    on = p_reported_on(params)[space.behaviour]
    with np.errstate(divide="ignore"):
        return np.log(np.stack([1.0 - on, on]))


class DriverMonitor:
    """The camera of one episode: :meth:`read` once every simulation step."""

    def __init__(self, params: DriverMonitoringParams, seed: int, step_length: float) -> None:
        self.params = params
        self.delay = round(params.latency / step_length)
        self._rng = np.random.default_rng(np.random.SeedSequence([seed, DMS_STREAM]))
        p = params.p_eyes_on
        self._p_on = {Kind.SAFE: p.safe, Kind.BLIND: p.blind, Kind.BRAKE: p.brake}
        self._queue: deque[bool | None] = deque()

    def read(self, behaviour: Kind) -> bool | None:
        """Capture this step's reading of a driver acting as ``behaviour`` (SAFE, BLIND or
        BRAKE: a mode's :attr:`~warnsim.modes.Mode.behaviour`) and return the reading that
        arrives now, captured ``latency`` earlier (``None``: a dropout, or none yet)."""
        u_gaze, u_class, u_drop = self._rng.random(3)
        on = bool(u_gaze < self._p_on[behaviour])
        reported = on if u_class < self.params.accuracy else not on
        self._queue.append(None if u_drop < self.params.dropout else reported)
        if len(self._queue) > self.delay:
            return self._queue.popleft()
        return None
