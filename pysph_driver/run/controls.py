"""Everyday run controls: output clocks, output choice, checkpoint clock, settled start.

`RunControls` gathers what a user may set on the command line on top of the
case (``sphdrive run/solve --out, --no-part, --gauge-interval,
--checkpoint-interval, --settle``). The controls of a run are stored in its
checkpoint, so that ``--resume`` continues with the same clocks.

Clocks (all in simulated seconds, except the checkpoint's wall clock):

* PART clock: PART_k at the end of the first step that starts at or after
  ``trec_ini + k * out`` (SPHysics; ``out`` from INDAT unless overridden); the
  ENERGY rows keep their own clock with the same interval.
* Gauge clock: gauge record k at the end of the first step that starts at or
  after ``trec_ini + k * gauge_interval`` (default: the PART interval, so the
  records fall on the PART steps).
* Checkpoint clock (wall time): ``sphdrive-checkpoint.npz`` is written at the
  start of a run, then at the first output step at least ``checkpoint_interval``
  wall seconds after the previous checkpoint, and at the end or stop.

Settled start: with ``settle_time > 0`` the generated particles first relax for
that long with every prescribed boundary (paddle, gate, wedge) at rest; then the
clock is set back to 0 and the run proper starts from the relaxed state, so the
start-up adjustment of the generated lattice is not part of the record.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from typing import Any

from ..errors import InputPathError

__all__ = ["DEFAULT_CHECKPOINT_INTERVAL", "CheckpointClock", "RunControls"]

DEFAULT_CHECKPOINT_INTERVAL = 60.0
"""Wall seconds between two checkpoints of a running run (besides its start, end and stop)."""


@dataclass(frozen=True)
class RunControls:
    """Output and start-up controls of a run.

    Attributes
    ----------
    out : PART (and ENERGY) interval [s]; ``None``: INDAT's ``out``
    part_files : write PART_#### (and VORT_####, RESTART); ``False``: gauges only. EPART, DT
        (its EPART row only), ENERGY, run.json and the checkpoint are always written
    gauge_interval : interval of the in-situ gauge records [s]; ``None``: the PART interval
    checkpoint_interval : wall seconds between checkpoints (0: at every output step)
    settle_time : simulated seconds of relaxation with the boundaries at rest before t = 0
    """

    out: float | None = None
    part_files: bool = True
    gauge_interval: float | None = None
    checkpoint_interval: float = DEFAULT_CHECKPOINT_INTERVAL
    settle_time: float = 0.0

    def __post_init__(self) -> None:
        for name in ("out", "gauge_interval"):
            value = getattr(self, name)
            if value is not None and not value > 0:
                raise InputPathError(f"{name.replace('_', '-')} must be positive, got {value}")
        if not self.checkpoint_interval >= 0:
            raise InputPathError(f"checkpoint-interval must be 0 or positive, got {self.checkpoint_interval}")
        if not self.settle_time >= 0:
            raise InputPathError(f"settle time must be 0 or positive, got {self.settle_time}")

    def interval(self, indat_out: float) -> float:
        """The PART interval [s]."""
        return indat_out if self.out is None else float(self.out)

    def gauge_step(self, indat_out: float) -> float:
        """The gauge interval [s]."""
        return self.interval(indat_out) if self.gauge_interval is None else float(self.gauge_interval)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (checkpoint, run.json)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None) -> RunControls:
        """The inverse of `to_dict` (unknown keys ignored; a missing dict gives the defaults)."""
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in (data or {}).items() if k in known})


class CheckpointClock:
    """When the next checkpoint is due: ``interval`` wall seconds after the previous one."""

    def __init__(self, interval: float, clock: Callable[[], float] = _time.monotonic) -> None:
        self.interval = float(interval)
        self._clock = clock
        self._last = clock()

    def due(self) -> bool:
        """Whether a checkpoint is due now."""
        return self._clock() - self._last >= self.interval

    def mark(self) -> None:
        """A checkpoint was taken now."""
        self._last = self._clock()
