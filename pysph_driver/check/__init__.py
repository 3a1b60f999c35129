"""Checks of a case before anything is generated: validation, particle estimate, supported options.

``check_case_file(path) -> CheckResult`` is ``sphdrive check``: it parses and validates a case
file, estimates its particle count and memory (:mod:`.estimate`) and describes it
(:mod:`.describe`). :mod:`.support` refuses, by name and line, the options the solver does not
run; ``sphdrive run`` and ``solve`` call it before they start.
"""

from __future__ import annotations

from .case import CheckResult, case_warnings, cfl_time_step, check_case_file
from .describe import describe_case
from .estimate import CaseEstimate, check_size, estimate_case
from .support import (
    check_case_supported,
    check_directory_supported,
    check_indat_supported,
    unsupported_options,
)

__all__ = [
    "CaseEstimate",
    "CheckResult",
    "case_warnings",
    "cfl_time_step",
    "check_case_file",
    "check_case_supported",
    "check_directory_supported",
    "check_indat_supported",
    "check_size",
    "describe_case",
    "estimate_case",
    "unsupported_options",
]
