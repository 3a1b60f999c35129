"""Numerical experiments beside the pipeline: harnesses that judge a scheme, not stages of a run.

:mod:`.standing_wave` runs a linear standing wave in an X-periodic channel and measures the
numerical damping of a scheme (``validation/standing_wave``). The names below are imported on
first use: importing this package does not load the kernel.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:
    from .standing_wave import StandingWaveCase, StandingWaveResult, dispersion, run_standing_wave

_PUBLIC = {
    "StandingWaveCase": ".standing_wave",
    "StandingWaveResult": ".standing_wave",
    "dispersion": ".standing_wave",
    "run_standing_wave": ".standing_wave",
}
__all__ = ["StandingWaveCase", "StandingWaveResult", "dispersion", "run_standing_wave"]
__getattr__, __dir__ = lazy_exports(__name__, _PUBLIC)
