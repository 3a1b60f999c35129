"""The still-water level of the gauges: by default the level the generator filled the water to.

INDAT's ``h_SWL`` is the depth SPHysics uses for the sound speed; a case file
may set it apart from the water it fills (SPHysics' Case3 fills to 19 mm below
it, so the gauges read eta = -19 mm at rest). The gauges' default is therefore
the *filled* level: the free surface that the gauges themselves read in the
initial frame (the generated particles, IPART), the median over the gauges
that are wet there. Where it differs from ``h_SWL`` by more than a tenth of a
particle spacing a `SphdriveWarning` says so; ``--still-water-level`` chooses
another level. Where the initial water is not level at the gauges (its surface
spans more than two particle spacings, e.g. a dam break's reservoir) or no
gauge is wet, ``h_SWL`` is kept.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import SphdriveWarning
from ..particles import ParticleSet
from .definitions import Gauge
from .sampler import GaugeSampler, SamplerParams

__all__ = ["filled_water_level", "still_water_sampler"]


def filled_water_level(sampler: GaugeSampler, initial: ParticleSet) -> float | None:
    """The level of the initial (generated) water at the gauges [m], or ``None`` if it is not level.

    ``None`` when no gauge is wet in ``initial`` or when the wet gauges' surfaces span
    more than ``2 dz`` (water that is not at rest at a common level).
    """
    surface = np.asarray(sampler.sample(initial)["surface_z"], dtype=np.float64)
    wet = surface[np.isfinite(surface)]
    if wet.size == 0 or float(wet.max() - wet.min()) > 2 * sampler.params.dz:
        return None
    return float(np.median(wet))


def still_water_sampler(
    gauges: Sequence[Gauge],
    params: Any,
    initial: ParticleSet,
    still_water_level: float | None = None,
    *,
    what: str = "filled",
) -> GaugeSampler:
    """A `GaugeSampler` whose still-water level is ``still_water_level`` or, by default, the filled level.

    ``what`` names the initial water in the warning (``"filled"``, or ``"settled"`` for the
    particles of a settled start, `pysph_driver.run.settle`).

    Warns
    -----
    SphdriveWarning
        When the filled level differs from ``h_SWL`` by more than ``dz / 10``.
    """
    if still_water_level is not None:
        return GaugeSampler(gauges, params, initial, still_water_level=still_water_level)
    sampler = GaugeSampler(gauges, params, initial)
    level = filled_water_level(sampler, initial)
    p = SamplerParams.from_any(params)
    if level is None:
        return sampler
    if abs(level - p.h_SWL) > 0.1 * p.dz:
        warnings.warn(
            f"gauges: the still-water level is the {what} water level z = {level:.4f} m, "
            f"{1000 * (level - p.h_SWL):+.1f} mm from h_SWL = {p.h_SWL:.4f} m (INDAT); "
            "give --still-water-level to use another",
            SphdriveWarning,
            stacklevel=2,
        )
    return GaugeSampler(gauges, params, initial, still_water_level=level)
