"""CF metadata of every NetCDF file sphdrive writes, declared in one place.

The gauge files follow CF-1.8 discrete sampling geometries (CF §9, Appendix H):

* ``<name>.nc``: ``featureType = "timeSeries"``, orthogonal multidimensional
  representation, ``eta(time, gauge)``;
* ``<name>_profiles.nc``: ``featureType = "timeSeriesProfile"``, ``u, w, p,
  vorticity (time, gauge, z)`` on fixed levels ``z(z)``.

The gauge names are the variable ``gauge`` (``cf_role = "timeseries_id"``), named after
its dimension so that ``xarray.open_dataset`` makes them the ``gauge`` index
(``ds.eta.sel(gauge="G01")``). The first record is the initial state (t = 0, IPART),
the last the final state (EPART, which is not on the output clock); ``output(time)``
names the legacy output of each record. The time is CF "seconds since" a nominal
epoch: `pysph_driver.open_gauges` opens a file with it as float seconds. The paddle of
the run is described in global ``paddle_*`` attributes (`paddle_attributes`).

Every variable's attributes sit next to its name below; the writers
(:mod:`pysph_driver.netcdf.gauge_writer`) copy them verbatim. Standard names were checked
against the CF standard-name table (v93, as packaged with the IOOS compliance
checker); quantities without a fitting standard name (the across-flume
vorticity component, the bed height above the flume datum) carry a
``long_name`` only.
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import __version__
from ..options import PaddleType

__all__ = [
    "CONVENTIONS",
    "ETA_VARIABLES",
    "FILL_VALUE",
    "PROFILE_VARIABLES",
    "REFERENCES",
    "TIME_UNITS",
    "VariableSpec",
    "case_attributes",
    "global_attributes",
    "paddle_attributes",
    "paddle_period",
]

CONVENTIONS = "CF-1.8"
TIME_UNITS = "seconds since 2000-01-01 00:00:00"
"""Simulated time; the reference date is a nominal epoch (the start of the run), not a real date."""
CALENDAR = "standard"
FILL_VALUE = 9.969209968386869e36
"""``_FillValue`` of every data variable (netCDF's default double fill); NaN in memory."""
NAME_STRLEN = "name_strlen"
OUTPUT_STRLEN = "output_strlen"
OUTPUT_STRLEN_SIZE = 12
"""Characters of the ``output`` variable (``PART_0001`` .. ``PART_99999999`` fit)."""
INSTITUTION = "sphdrive developers"
REFERENCES = (
    "Makris, C. V., Memos, C. D. and Krestenitis, Y. N., Numerical simulation of near-shore wave breaking "
    "using SPH method (vorticity: their Eq. 14); "
    "Stansby, P. K. and Feng, T. (2005), Kinematics and depth-integrated terms in surf zone waves from "
    "laboratory measurement, J. Fluid Mech. 529, 279-310; "
    "Gomez-Gesteira, M., Rogers, B. D., Crespo, A. J. C., Dalrymple, R. A., Narayanaswamy, M. and "
    "Dominguez, J. M. (2012), SPHysics - development of a free-surface fluid solver - Part 1: Theory and "
    "formulations, Computers & Geosciences 48, 289-299"
)


@dataclass(frozen=True)
class VariableSpec:
    """One NetCDF variable: name, dimensions, type and CF attributes.

    ``fill`` gives the variable a ``_FillValue`` (:data:`FILL_VALUE`) so NaN
    samples are stored as fill and decoded back to NaN.
    """

    name: str
    dims: tuple[str, ...]
    attrs: Mapping[str, Any] = field(default_factory=dict)
    dtype: str = "f8"
    fill: bool = False


_TIME = VariableSpec(
    "time",
    ("time",),
    {
        "standard_name": "time",
        "long_name": "simulated time",
        "units": TIME_UNITS,
        "calendar": CALENDAR,
        "axis": "T",
        "comment": "time since the start of the simulation; the reference date is nominal",
    },
)
_GAUGE_NAME = VariableSpec(
    "gauge",
    ("gauge", NAME_STRLEN),
    {"long_name": "gauge name", "cf_role": "timeseries_id", "_Encoding": "utf-8"},
    dtype="S1",
)
"""Named after its dimension, so that xarray makes the names the ``gauge`` index (``sel(gauge="G1")``)."""
_OUTPUT = VariableSpec(
    "output",
    ("time", OUTPUT_STRLEN),
    {
        "long_name": "legacy output of the record: IPART (the initial state), PART_#### or EPART (the final "
        "state, not on the output clock)",
        "_Encoding": "utf-8",
    },
    dtype="S1",
)
_X = VariableSpec(
    "x",
    ("gauge",),
    {"long_name": "gauge position along the flume (x of the SPHysics domain)", "units": "m"},
)
_BED = VariableSpec(
    "bed_elevation",
    ("gauge",),
    {
        "long_name": (
            "bed elevation above the flume datum z = 0 (highest fixed boundary particle, interpolated)"
        ),
        "units": "m",
        "coordinates": "x",
    },
)
_DEPTH = VariableSpec(
    "still_water_depth",
    ("gauge",),
    {
        "standard_name": "sea_floor_depth_below_mean_sea_level",
        "long_name": "still-water depth at the gauge",
        "units": "m",
        "positive": "down",
        "coordinates": "x",
        "comment": "still-water level minus bed elevation; the still-water level stands for mean sea level",
    },
)
_ETA = VariableSpec(
    "eta",
    ("time", "gauge"),
    {
        "standard_name": "sea_surface_height_above_mean_sea_level",
        "long_name": "free-surface elevation above the still-water level",
        "units": "m",
        "coordinates": "x",
        "comment": (
            "z where the SPH kernel sum sum_j V_j W(r - r_j) over fluid particles first drops below "
            "the threshold going up a vertical line (spacing dz/4), plus a calibration offset that makes a "
            "flat still lattice read its top particle row, minus the still-water level; fill where dry"
        ),
    },
    fill=True,
)
_Z = VariableSpec(
    "z",
    ("z",),
    {"long_name": "height above the flume datum z = 0", "units": "m", "axis": "Z", "positive": "up"},
)
_PROFILE_COMMENT = (
    "Shepard-normalised SPH interpolation sum_j V_j f_j W / sum_j V_j W over fluid particles; "
    "fill below bed + 1.5 h and where the kernel sum is below the threshold (out of the water)"
)


def _profile(name: str, attrs: dict[str, Any]) -> VariableSpec:
    return VariableSpec(
        name, ("time", "gauge", "z"), {**attrs, "coordinates": "x", "comment": _PROFILE_COMMENT}, fill=True
    )


_U = _profile(
    "u", {"standard_name": "sea_water_x_velocity", "long_name": "horizontal velocity", "units": "m s-1"}
)
_W = _profile(
    "w", {"standard_name": "upward_sea_water_velocity", "long_name": "vertical velocity", "units": "m s-1"}
)
_P = _profile(
    "p",
    {
        "standard_name": "sea_water_pressure_due_to_sea_water",
        "long_name": "pressure relative to the free surface (SPHysics equation of state)",
        "units": "Pa",
    },
)
_VORT = _profile(
    "vorticity", {"long_name": "vorticity about the across-flume axis, dw/dx - du/dz", "units": "s-1"}
)

ETA_VARIABLES: tuple[VariableSpec, ...] = (_TIME, _OUTPUT, _GAUGE_NAME, _X, _BED, _DEPTH, _ETA)
"""Variables of the ``timeSeries`` file, in writing order."""
PROFILE_VARIABLES: tuple[VariableSpec, ...] = (
    _TIME,
    _OUTPUT,
    _GAUGE_NAME,
    _X,
    _BED,
    _DEPTH,
    _Z,
    _U,
    _W,
    _P,
    _VORT,
)
"""Variables of the ``timeSeriesProfile`` file, in writing order."""

_TITLES = {
    "timeSeries": "sphdrive SPH wave gauges: free-surface elevation",
    "timeSeriesProfile": "sphdrive SPH gauges: velocity, pressure and vorticity profiles",
}


def _attribute_value(value: Any) -> Any:
    """A value netCDF-3 can store as an attribute (int32, float64, text)."""
    if isinstance(value, (bool, np.bool_)):
        return np.int32(int(value))
    if isinstance(value, (int, np.integer)):
        return np.int32(value) if -(2**31) <= int(value) < 2**31 else np.float64(value)
    if isinstance(value, (float, np.floating)):
        return np.float64(value) if math.isfinite(value) else str(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        if arr.dtype.kind in "biuf" and arr.size:
            return arr.astype(np.float64 if arr.dtype.kind == "f" else np.int32)
        return ", ".join(str(v) for v in np.ravel(arr))
    return str(value)


def case_attributes(metadata: Mapping[str, Any]) -> dict[str, Any]:
    """Provenance attributes ``case_<key>`` for every case/INDAT parameter in ``metadata``."""
    return {f"case_{key}": _attribute_value(value) for key, value in metadata.items() if value is not None}


def global_attributes(
    feature_type: str,
    metadata: Mapping[str, Any],
    *,
    extra: Mapping[str, Any] | None = None,
    title: str | None = None,
    history: str | None = None,
) -> dict[str, Any]:
    """Global attributes of a gauge file.

    Parameters
    ----------
    feature_type
        ``"timeSeries"`` or ``"timeSeriesProfile"``.
    metadata
        Case/INDAT parameters, written as ``case_<key>``.
    extra
        Further global attributes (e.g. sampler settings), written as given.
    title, history
        Override the default title; a line to put in ``history`` (a timestamp is prepended).
    """
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs: dict[str, Any] = {
        "Conventions": CONVENTIONS,
        "featureType": feature_type,
        "title": title or _TITLES[feature_type],
        "institution": INSTITUTION,
        "source": f"sphdrive {__version__}: 2-D weakly compressible SPH (SPHysics-compatible)",
        "history": f"{stamp}: {history or 'written by sphdrive ' + __version__}",
        "references": REFERENCES,
        "sphdrive_version": __version__,
    }
    attrs.update({k: _attribute_value(v) for k, v in (extra or {}).items()})
    attrs.update(case_attributes(metadata))
    return attrs


PADDLE_TYPES = {1: "piston", 2: "piston-flap", 3: "piston following a motion table"}
"""``i_paddleType`` of the wavemaker record and its name."""


def paddle_attributes(wavemaker: Any) -> dict[str, Any]:
    """Global ``paddle_*`` attributes of a wavemaker record (`pysph_driver.legacy.Wavemaker`).

    They make a gauge file self-contained: ``sphdrive analyze`` takes the wave period
    from ``paddle_period`` and ``sphdrive convert`` the origin of ``x_from_paddle`` gauge
    positions from ``paddle_x_mean``, with no legacy ``wavemaker`` file. Lengths in m,
    times in s; the per-frequency values are arrays (one entry per frequency). Empty
    when the record declares no paddle (``iopt_wavemaker = 0``) or is ``None``.
    """
    if wavemaker is None or wavemaker.iopt_wavemaker != 1:
        return {}
    comps = wavemaker.components
    attrs: dict[str, Any] = {
        "paddle_type": np.int32(wavemaker.i_paddleType),
        "paddle_type_name": PADDLE_TYPES.get(wavemaker.i_paddleType, "unknown"),
        "paddle_first_particle": np.int32(wavemaker.nwavemaker_ini),
        "paddle_last_particle": np.int32(wavemaker.nwavemaker_end),
        "paddle_x_mean": np.float64(wavemaker.X_PaddleCentre),
        "paddle_x_start": np.float64(wavemaker.X_PaddleStart),
        "paddle_still_water_level": np.float64(wavemaker.paddle_SWL),
        "paddle_flap_length": np.float64(wavemaker.flap_length),
        "paddle_stroke": np.float64(wavemaker.stroke),
        "paddle_start_time": np.float64(wavemaker.twavemaker),
        "paddle_n_frequencies": np.int32(len(comps)),
    }
    if comps:
        for key, name in (
            ("amplitude", "A_wavemaker"),
            ("period", "Period"),
            ("phase", "phase"),
            ("component_start_time", "twinitial"),
        ):
            attrs[f"paddle_{key}"] = np.array([getattr(c, name) for c in comps], dtype=np.float64)
    if wavemaker.i_paddleType == PaddleType.TABLE:
        attrs["paddle_motion_file"] = str(wavemaker.paddle_fileName)
    return attrs


def paddle_period(attrs: Mapping[str, Any]) -> float | None:
    """The wave period of a one-frequency paddle from a gauge file's attributes (else ``None``)."""
    period = np.atleast_1d(np.asarray(attrs.get("paddle_period", []), dtype=np.float64))
    if period.size != 1 or not period[0] > 0:
        return None
    return float(period[0])
