"""The checkpoint file of a run: what ``--resume`` continues from, bit for bit.

``sphdrive-checkpoint.npz`` in the run directory is rewritten (atomically) at
the start of a run, at output steps on a wall clock of its own
(`pysph_driver.run.controls.RunControls.checkpoint_interval`) and at the end or stop. It holds the kernel's
complete run state (`Solver.checkpoint`: two flat buffers in the kernel's own
layout, version-checked by the kernel) and the output loop's own state (the PART
number, the ENERGY clock, the DT and ENERGY rows written so far, the number of
gauge records), with the solver configuration it was made with, so that a
resumed run can check that its inputs are the same, and the run's controls
(output clocks, settled start), so that it goes on with the same ones. It is an NPZ file of plain
arrays and one JSON string: no pickles, so reading one runs no code.
"""

from __future__ import annotations

import json
import os
import secrets
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputPathError

if TYPE_CHECKING:
    from ..legacy.indat import Indat

__all__ = [
    "CHECKPOINT",
    "Checkpoint",
    "LoopState",
    "read_checkpoint",
    "resumed_overrides",
    "write_checkpoint",
]

CHECKPOINT = "sphdrive-checkpoint.npz"
FORMAT_VERSION = 1


@dataclass
class LoopState:
    """Where the output loop of a run stands (`pysph_driver.run.loop`)."""

    ngrab: int = 0  #: PART files written
    t_energy: float = 0.0  #: time of the last ENERGY row [s]
    dt_rows: list[list[float]] = field(default_factory=list)  #: DT rows of the PART files
    energy_rows: list[list[float]] = field(default_factory=list)  #: ENERGY rows
    files: list[str] = field(default_factory=list)  #: PART files, in order
    gauge_records: int = 0  #: records in gauges.nc
    body_history: str = ""  #: MovingBodyHistory.out so far (floating bodies)
    detail: list[float] = field(default_factory=list)  #: DETPART clock: last time, count, last step
    vtk: list[list[float | str]] = field(default_factory=list)  #: (time, VTP file) of particles.pvd


@dataclass
class Checkpoint:
    """A run's state at one moment between two steps."""

    real: NDArray[np.float64]
    integer: NDArray[np.int32]
    loop: LoopState
    config: dict[str, Any]
    time: float
    itime: int
    tmax: float
    gauge_file: str | None = None
    still_water_level: float | None = None
    vtk: bool = False  #: the run writes the VTK series (--vtk)
    controls: dict[str, Any] | None = None  #: RunControls.to_dict() (None: a checkpoint without them)
    settle_steps: int = 0  #: steps of the settled start before t = 0


def write_checkpoint(path: Path, cp: Checkpoint) -> Path:
    """Write ``cp`` to ``path`` atomically (a temporary file renamed over it)."""
    path = Path(path)
    meta = {
        "format_version": FORMAT_VERSION,
        "loop": cp.loop.__dict__,
        "config": cp.config,
        "time": cp.time,
        "itime": cp.itime,
        "tmax": cp.tmax,
        "gauge_file": cp.gauge_file,
        "still_water_level": cp.still_water_level,
        "vtk": cp.vtk,
        "controls": cp.controls,
        "settle_steps": cp.settle_steps,
    }
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        with open(tmp, "wb") as fh:
            np.savez(fh, real=cp.real, integer=cp.integer, meta=np.array(json.dumps(meta)))
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def read_checkpoint(path: Path) -> Checkpoint:
    """Read a checkpoint file.

    Raises
    ------
    InputPathError
        The file is missing or is not a checkpoint of this format.
    """
    path = Path(path)
    if not path.is_file():
        raise InputPathError(
            f"{path.parent} has no checkpoint ({path.name}): only runs of this sphdrive "
            "version that reached their first output can be resumed"
        )
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            real = np.array(data["real"], dtype=np.float64)
            integer = np.array(data["integer"], dtype=np.int32)
        if meta.get("format_version") != FORMAT_VERSION:
            raise ValueError(f"format version {meta.get('format_version')}")
        return Checkpoint(
            real=real,
            integer=integer,
            loop=LoopState(**meta["loop"]),
            config=meta["config"],
            time=float(meta["time"]),
            itime=int(meta["itime"]),
            tmax=float(meta["tmax"]),
            gauge_file=meta.get("gauge_file"),
            still_water_level=meta.get("still_water_level"),
            vtk=bool(meta.get("vtk", False)),
            controls=meta.get("controls"),
            settle_steps=int(meta.get("settle_steps", 0)),
        )
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputPathError(f"{path} is not a readable sphdrive checkpoint ({exc})") from None


def resumed_overrides(config: dict[str, Any], indat: Indat) -> dict[str, Any]:
    """The `SolverConfig` overrides that continue the run whose configuration was ``config``.

    Every field that INDAT does not set (`pysph_driver.solver.core.option_fields`: compat,
    shifting, SPS model, the low-dissipation scheme, the safety limits, ...) is taken from
    ``config``; a field missing there (an older checkpoint) keeps its default. The fields
    INDAT sets come from ``indat``, so that an edited INDAT shows as a changed configuration,
    except those that the run's numerics preset (`pysph_driver.solver.numerics.preset_of`)
    overrides, which it sets again as the run did.
    """
    from ..solver.core import option_fields
    from ..solver.numerics import apply_preset, preset_of

    overrides = {name: config[name] for name in option_fields(indat) if name in config}
    apply_preset(overrides, preset_of(config))
    return overrides
