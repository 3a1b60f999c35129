"""Two particle frames of the synthetic flume (still, then moving) and the CF-checker assertion.

Shared by the NetCDF, convert and analysis tests (formerly defined in ``tests/test_netcdf.py``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tests.helpers.flume import RHO0, flume

DEPTH = 0.2


def frames() -> list:
    still = flume(lambda x: np.full_like(x, DEPTH))
    moving = flume(
        lambda x: DEPTH + 0.02 * np.cos(2 * np.pi * x),
        u_of=lambda x, z: 0.1 + z,
        w_of=lambda x, z: 0.05 * z,
        p_of=lambda x, z: RHO0 * 9.81 * (DEPTH - z),
    )
    return [(0.0, still), (0.05, moving)]


def assert_cf_compliant(*paths: Path) -> None:
    """Run the IOOS compliance checker's ``cf:1.8`` suite, strict (warnings fail too).

    The checker is in the ``test`` and ``dev`` extras: a missing one fails, it is not skipped.
    """
    from compliance_checker import runner  # slow to import: only where it is used

    runner.CheckSuite().load_all_available_checkers()
    for path in paths:
        report = path.with_suffix(".cf.txt")
        passed, errors = runner.ComplianceChecker.run_checker(
            str(path),
            ["cf:1.8"],
            verbose=1,
            criteria="strict",
            output_filename=str(report),
            output_format="text",
        )
        assert passed and not errors, report.read_text()
