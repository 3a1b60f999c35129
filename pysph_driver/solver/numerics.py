"""Named numerics presets: the SPHysics scheme as the case file says, or the low-dissipation one.

``--numerics modern`` (``sphdrive run`` and ``sphdrive solve``), `modern_config` or
``SolverConfig(**numerics_overrides("modern"))`` switch the pieces of the low-dissipation
scheme of issue 16 on together, over whatever the case file chose:

* density diffusion, delta-SPH with the hydrostatic correction of Fourtakas et al. (2019),
  delta = 0.1, fluid pairs (``i_density_diffusion``; `pysph_driver.options.DensityDiffusion`),
  and no periodic density filter (the diffusion replaces it);
* the symmetric corrected pressure gradient in the bulk with the free-surface fallback
  (``i_pressure_gradient``; `pysph_driver.options.PressureGradient`);
* laminar viscosity at the physical nu = 1e-6 m2/s, no artificial viscosity and no SPS;
* a free-slip repulsive wall (``visc_wall = 0``).
* particle shifting, positions only (``i_shifting = 2``, `pysph_driver.options.Shifting`):
  it conserves linear momentum to round-off; the ALE corrections of ``i_shifting = 1`` do not.

The kernel, the smoothing length, the integrator, XSPH and the boundary condition stay
those of the case: the scheme is meant for the Wendland kernel (``i_kernel = 5``) with an h
coefficient of 1.3 or more, and on the standing wave it reaches its lowest damping over a
dynamic-boundary bed with XSPH kept (validation/modern_scheme/README.md: switching XSPH off
doubled the loss there; the repulsive wall's velocity-dependent force dominates the loss
over a repulsive bed). The fields that a preset
sets are recorded in ``run.json`` (``numerics``: every `SolverConfig` field of the run, and
``numerics_preset``).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from ..options import DensityDiffusion, DensityFilter, PressureGradient, Shifting, Viscosity

if TYPE_CHECKING:
    from .core import SolverConfig

__all__ = [
    "MODERN",
    "PRESETS",
    "apply_preset",
    "check_preset",
    "modern_config",
    "numerics_overrides",
    "preset_of",
]

#: The SolverConfig fields of the modern preset.
MODERN: dict[str, int | float] = {
    "i_density_diffusion": int(DensityDiffusion.FOURTAKAS),
    "delta_sph": 0.1,
    "i_density_filter": int(DensityFilter.NONE),
    "i_pressure_gradient": int(PressureGradient.CORRECTED),
    "i_viscos": int(Viscosity.LAMINAR),
    "viscos_val": 1.0e-6,
    "visc_wall": 0.0,
    "i_shifting": int(Shifting.PLAIN),  # positions only: conserves momentum (ALE terms do not, to 2nd order)
}

#: The presets by name: "sphysics" is the case file's own numerics (no override).
MODERN_CAVEAT = (
    "--numerics modern is experimental: its corrected pressure gradient does not hold still water "
    "at rest (a 60-s still tank speeds up to 2-4 m/s and its surface falls 14-16 cm), and over "
    "dynamic boundaries fluid particles leak through the walls (2 % of a piston flume in 9 s); "
    "see validation/long_run/README.md and validation/wavemaker/README.md"
)
"""The warning every run with the modern preset gives (measured, issue 16)."""

PRESETS: dict[str, dict[str, int | float]] = {"sphysics": {}, "modern": MODERN}


def numerics_overrides(name: str) -> dict[str, int | float]:
    """The `SolverConfig` overrides of the preset ``name`` (a key of `PRESETS`)."""
    try:
        return dict(PRESETS[name])
    except KeyError:
        raise ValueError(f"unknown numerics preset {name!r} (expected one of {', '.join(PRESETS)})") from None


def modern_config(config: SolverConfig) -> SolverConfig:
    """``config`` with the modern preset's fields switched on."""
    return dataclasses.replace(config, **numerics_overrides("modern"))  # type: ignore[arg-type]


def preset_of(config: dict[str, object]) -> str:
    """The name of the preset whose fields ``config`` (a `SolverConfig` as a dict) has, else "sphysics"."""
    modern = all(config.get(k) == v for k, v in MODERN.items())
    return "modern" if modern else "sphysics"


def check_preset(name: str, sphysics_compat: bool = False) -> None:
    """Refuse an unknown preset, or "modern" with ``sphysics_compat`` (`InputPathError`).

    The compatibility mode reproduces the original's defects; it has no modern scheme.
    """
    from ..errors import InputPathError

    if name not in PRESETS:
        raise InputPathError(f"unknown numerics preset {name!r} (expected one of {', '.join(PRESETS)})")
    if name != "sphysics" and sphysics_compat:
        raise InputPathError(f"--numerics {name} cannot be combined with --sphysics-compat")


def apply_preset(overrides: dict[str, object], name: str, sphysics_compat: bool = False) -> None:
    """Add the preset ``name``'s fields to the `SolverConfig` overrides of a run (`check_preset` first)."""
    check_preset(name, sphysics_compat)
    overrides.update(PRESETS[name])
    if name == "modern":
        import warnings

        from ..errors import SphdriveWarning

        warnings.warn(MODERN_CAVEAT, SphdriveWarning, stacklevel=2)
