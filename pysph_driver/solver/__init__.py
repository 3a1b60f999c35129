"""The solver: the compiled Fortran kernel behind `Solver` and `SolverConfig`.

:mod:`.native` is the thin layer (import guard, name tables, ``_call`` and the error codes),
:mod:`.core` the facade (`SolverConfig` from an INDAT record, `Solver` owning one kernel
instance), :mod:`.motion` the prescribed boundary motion (paddles, gates, wedges) in the plain
parameters the kernel takes, :mod:`.energy_budget` the kernel's energy budget diagnostic.
The names below are imported on first use: importing this package does not load the kernel.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:
    from .core import Solver, SolverConfig
    from .energy_budget import BudgetInterval, BudgetReading, read_budget, restart_budget
    from .motion import GateMotion, PaddleMotion, WedgeMotion, read_paddle_table, read_wedge_table
    from .native import STATE_ARRAYS, get_num_threads, kernel_defaults, kernel_values, set_num_threads

_PUBLIC = {
    "STATE_ARRAYS": ".native",
    "BudgetInterval": ".energy_budget",
    "BudgetReading": ".energy_budget",
    "GateMotion": ".motion",
    "PaddleMotion": ".motion",
    "Solver": ".core",
    "SolverConfig": ".core",
    "WedgeMotion": ".motion",
    "get_num_threads": ".native",
    "kernel_defaults": ".native",
    "kernel_values": ".native",
    "read_budget": ".energy_budget",
    "read_paddle_table": ".motion",
    "read_wedge_table": ".motion",
    "restart_budget": ".energy_budget",
    "set_num_threads": ".native",
}
__all__ = [
    "STATE_ARRAYS",
    "BudgetInterval",
    "BudgetReading",
    "GateMotion",
    "PaddleMotion",
    "Solver",
    "SolverConfig",
    "WedgeMotion",
    "get_num_threads",
    "kernel_defaults",
    "kernel_values",
    "read_budget",
    "read_paddle_table",
    "read_wedge_table",
    "restart_budget",
    "set_num_threads",
]
__getattr__, __dir__ = lazy_exports(__name__, _PUBLIC)
