"""Helpers of the SPHysics-restart tests: set INDAT's i_restartRun, compare PART files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pysph_driver.legacy import read_indat, read_particle_file

RESTART_LINE = 37  # i_restartRun in INDAT (docs/spec/formats.md §INDAT)


def set_mode(run: Path, mode: int) -> None:
    """Set i_restartRun of the run directory's INDAT."""
    lines = (run / "INDAT").read_text().splitlines()
    lines[RESTART_LINE - 1] = str(mode)
    (run / "INDAT").write_text("\n".join(lines) + "\n")
    assert read_indat(run / "INDAT").i_restartRun == mode


def max_diff(a: Path, b: Path, cols: slice) -> float:
    """The largest difference of two particle files in the columns ``cols``."""
    return float(np.abs(read_particle_file(a)[:, cols] - read_particle_file(b)[:, cols]).max())
