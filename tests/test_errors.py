"""The sphdrive exceptions survive pickling (process pools send them between processes)."""

from __future__ import annotations

import pickle

import pytest

from pysph_driver.errors import (
    CapacityError,
    CaseFileError,
    LegacyFormatError,
    NumericalInstability,
    SolverError,
    UnsupportedOptionError,
)

ERRORS = [
    CaseFileError("case.txt", 8, "i_vort (integer)", "1.0e-6"),
    UnsupportedOptionError("case.txt", 4, "Riemann solvers are not supported"),
    LegacyFormatError("PART_0001", 12, "7 values expected, found 6"),
    SolverError("time step dt must be positive", 3),
    NumericalInstability("numerical instability: NaN", 0.25, 120, 17),
    CapacityError("the neighbour list exceeds its size limit"),
]


@pytest.mark.parametrize("error", ERRORS, ids=lambda e: type(e).__name__)
def test_errors_round_trip_through_pickle(error: Exception) -> None:
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error)
    assert str(copy) == str(error)
    assert vars(copy) == vars(error)
