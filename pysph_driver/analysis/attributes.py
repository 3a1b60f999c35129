"""CF attributes of every variable of the analysis file, declared in one place."""

from __future__ import annotations

from typing import Any

__all__ = ["MEAN", "PHASE_COMMENT", "VARIABLES"]

MEAN = "time: mean"
PHASE_COMMENT = (
    "ensemble (phase) average over the whole periods of the analysis window at each phase bin "
    "(Nadaoka et al. 1989); phase 0 is the window start"
)
_WET = "mean over the samples when the level is in the water"

VARIABLES: dict[str, dict[str, Any]] = {
    # -- coordinates
    "x": {"long_name": "gauge position along the flume (x of the SPHysics domain)", "units": "m"},
    "z": {"long_name": "height above the flume datum z = 0", "units": "m", "axis": "Z", "positive": "up"},
    "phase": {"long_name": "wave phase as a fraction of the period (bin centre)", "units": "1"},
    "gauge_name": {"long_name": "gauge name"},
    "time": {
        "standard_name": "time",
        "long_name": "centre of the analysis window",
        "calendar": "standard",
        "axis": "T",
        "comment": "the window is [analysis_t_start, analysis_t_end) (global attributes)",
    },
    "bed_x": {"long_name": "position along the flume of the bed profile points", "units": "m"},
    # -- gauge geometry (copied from the gauge file)
    "bed_elevation": {"long_name": "bed elevation above the flume datum z = 0", "units": "m"},
    "bed_profile": {
        "long_name": "bed elevation above the flume datum z = 0 along the flume",
        "units": "m",
        "comment": "from the run's initial fixed boundary particles, by the method of bed_elevation",
    },
    "still_water_depth": {
        "standard_name": "sea_floor_depth_below_mean_sea_level",
        "long_name": "still-water depth at the gauge",
        "units": "m",
        "positive": "down",
    },
    # -- free surface
    "setup": {
        "standard_name": "sea_surface_height_above_mean_sea_level",
        "cell_methods": MEAN,
        "long_name": "mean water level above the still-water level (set-down < 0, set-up > 0)",
        "units": "m",
        "comment": "mean over the wet samples; NaN where the gauge is dry too often",
    },
    "wet_fraction": {"long_name": "fraction of the window during which the gauge is wet", "units": "1"},
    "H_mean": {
        "standard_name": "sea_surface_wave_mean_height",
        "long_name": "mean zero-upcrossing wave height",
        "units": "m",
    },
    "H_rms": {"long_name": "root-mean-square zero-upcrossing wave height", "units": "m"},
    "H_max": {
        "standard_name": "sea_surface_wave_maximum_height",
        "long_name": "highest zero-upcrossing wave height",
        "units": "m",
    },
    "T_mean": {
        "standard_name": "sea_surface_wave_mean_period",
        "long_name": "mean zero-upcrossing period",
        "units": "s",
    },
    "n_waves": {"long_name": "number of complete zero-upcrossing waves in the window", "units": "1"},
    "H_phase": {"long_name": "crest-to-trough height of the phase-averaged surface", "units": "m"},
    "eta_crest": {
        "long_name": "crest elevation of the phase-averaged surface above still water",
        "units": "m",
    },
    "eta_trough": {
        "long_name": "trough elevation of the phase-averaged surface above still water",
        "units": "m",
    },
    "z_trough": {"long_name": "trough level (phase-averaged) above the flume datum", "units": "m"},
    "crest_phase": {"long_name": "phase of the crest of the phase-averaged surface", "units": "1"},
    "crest_arrival": {"long_name": "crest arrival time relative to the most seaward gauge", "units": "s"},
    "celerity": {
        "long_name": "crest celerity (positive shoreward)",
        "units": "m s-1",
        "comment": "1 / d(arrival)/dx of a local least-squares line through neighbouring gauges",
    },
    "celerity_ratio": {"long_name": "crest celerity over sqrt(g d), d the still-water depth", "units": "1"},
    "eta_phase": {
        "long_name": "phase-averaged free-surface elevation above the still-water level",
        "units": "m",
        "comment": PHASE_COMMENT,
    },
    # -- velocity profiles
    "u_depth_phase": {
        "long_name": "phase-averaged depth-averaged horizontal velocity",
        "units": "m s-1",
        "comment": "depth average over the wet levels of each sample, then " + PHASE_COMMENT,
    },
    "u_phase": {
        "standard_name": "sea_water_x_velocity",
        "long_name": "phase-averaged horizontal velocity",
        "units": "m s-1",
        "comment": PHASE_COMMENT,
    },
    "w_phase": {
        "standard_name": "upward_sea_water_velocity",
        "long_name": "phase-averaged vertical velocity",
        "units": "m s-1",
        "comment": PHASE_COMMENT,
    },
    "u_mean": {
        "standard_name": "sea_water_x_velocity",
        "long_name": "time-averaged horizontal velocity",
        "units": "m s-1",
        "cell_methods": MEAN,
        "comment": _WET,
    },
    "w_mean": {
        "standard_name": "upward_sea_water_velocity",
        "long_name": "time-averaged vertical velocity",
        "units": "m s-1",
        "cell_methods": MEAN,
        "comment": _WET,
    },
    "vorticity_mean": {
        "long_name": "time-averaged vorticity about the across-flume axis, dw/dx - du/dz",
        "units": "s-1",
        "cell_methods": MEAN,
        "comment": _WET,
    },
    "profile_wet_fraction": {
        "long_name": "fraction of the window during which the level is in the water",
        "units": "1",
    },
    "u_var": {
        "long_name": "mean square of the turbulent horizontal velocity u' = u - u_phase (phase-interpolated)",
        "units": "m2 s-2",
        "cell_methods": MEAN,
    },
    "w_var": {
        "long_name": "mean square of the turbulent vertical velocity w' = w - w_phase",
        "units": "m2 s-2",
        "cell_methods": MEAN,
    },
    "tke": {
        "long_name": "turbulent kinetic energy per unit mass k = (u'^2 + w'^2) / 2",
        "units": "m2 s-2",
        "cell_methods": MEAN,
    },
    "reynolds_stress": {
        "long_name": "kinematic Reynolds shear stress u'w' (time mean)",
        "units": "m2 s-2",
        "cell_methods": MEAN,
    },
    "undertow": {
        "long_name": "depth-averaged time-mean horizontal velocity below trough level (undertow)",
        "units": "m s-1",
        "cell_methods": MEAN,
        "comment": "negative is seaward; levels between the sampled near-bed level and the trough",
    },
    "undertow_flux": {
        "long_name": "undertow volume flux per unit width, undertow * (z_trough - bed)",
        "units": "m2 s-1",
        "cell_methods": MEAN,
    },
    "mass_transport": {
        "long_name": "time-mean volume flux per unit width above trough level",
        "units": "m2 s-1",
        "cell_methods": MEAN,
        "comment": "levels out of the water carry no flux; positive is shoreward",
    },
    "mass_transport_velocity": {
        "long_name": "depth average between trough and crest of the time-mean horizontal velocity",
        "units": "m s-1",
        "cell_methods": MEAN,
        "comment": _WET,
    },
}
