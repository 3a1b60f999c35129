"""The clock of the detailed recording (``DETPART_####``; docs/spec/clocks.md §loop,
docs/spec/clocks.md §detail).

SPHysics adds each step's dt to ``tdetail`` and, after the step's PART, filter and
ENERGY handling, writes ``DETPART_<i4.4 counter>`` when ``t_sta_det <= time <=
t_end_det`` and ``tdetail >= dtrec_det`` (``time`` is the time *after* the step),
then sets ``tdetail = 0``. ``tdetail`` counts from the start of the run, not from
``t_sta_det``, so the first file comes at the first step that ends at or after
``max(t_sta_det, dtrec_det)``. Recording is off when ``t_end_det < t_sta_det``.
Here ``tdetail >= dtrec_det`` is kept as ``time >= t_last + dtrec_det``, with
``t_last`` the time of the last DETPART (or of the start), the form the output loop
advances to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class DetailClock:
    """When the next DETPART file is due.

    Parameters
    ----------
    dtrec_det, t_sta_det, t_end_det
        Interval, start and end of the detailed recording [s] (INDAT lines 34-36).
    t_last
        The time the interval counts from: the start time of the run.
    """

    dtrec_det: float
    t_sta_det: float
    t_end_det: float
    t_last: float = 0.0
    count: int = 0
    last_step: int = -1

    @property
    def enabled(self) -> bool:
        """Whether the run records at all (``t_sta_det <= t_end_det``)."""
        return self.t_sta_det <= self.t_end_det

    def target(self, time: float) -> float:
        """The time a step must end at (or after) for the next DETPART; ``inf`` if none is to come."""
        if not self.enabled or time > self.t_end_det:
            return math.inf
        return max(self.t_sta_det, self.t_last + self.dtrec_det)

    def due(self, time: float, itime: int) -> bool:
        """Whether the step ``itime`` that ended at ``time`` writes a DETPART (at most one per step)."""
        return itime != self.last_step and self.target(time) <= time <= self.t_end_det

    def mark(self, time: float, itime: int) -> str:
        """Record a DETPART written at the end of step ``itime``; return its file name."""
        self.t_last, self.last_step = time, itime
        self.count += 1
        return f"DETPART_{self.count:04d}"
