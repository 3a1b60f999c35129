"""The compiled Fortran kernel's Python side: import guard, name tables, calls and errors.

`pysph_driver.solver.core` builds `Solver` and `SolverConfig` on these. Every call into the
generated f90wrap module goes through `_call`, which turns the kernel's ``(ierr, errmsg)``
into the exception class of that code (`errors.FORTRAN_ERRORS`).
"""

from __future__ import annotations

import os
import re
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import FORTRAN_ERRORS, NumericalInstability, SolverError

__all__ = [
    "INT_ARRAYS",
    "RIEMANN_ARRAYS",
    "STATE_ARRAYS",
    "get_num_threads",
    "kernel_defaults",
    "kernel_values",
    "set_num_threads",
]

# How OpenMP threads wait between the kernel's parallel loops (docs/benchmarks.md, "Waiting
# threads"). libgomp's default spins for ~300k iterations, which steals the cores from any
# other busy process (two 2-thread runs on 2 cores ran ~10x slower); OMP_WAIT_POLICY=PASSIVE
# sleeps at once, but waking a sleeping thread costs ~45 us per parallel loop on these
# machines, far more than a loop over 5 k particles. A short spin (GOMP_SPINCOUNT=1000, a few
# microseconds) costs ~3.5 us per loop on an idle machine and stays within 2-3x of PASSIVE
# when the cores are shared. libgomp reads this when the extension is loaded; an explicit
# OMP_WAIT_POLICY or GOMP_SPINCOUNT wins (other OpenMP runtimes ignore GOMP_SPINCOUNT).
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "1000")

try:
    from .. import _sphwrap as _wrap  # type: ignore[attr-defined, unused-ignore]  # written at build time
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError(
        "the compiled sphdrive kernel (pysph_driver._sph) could not be imported; "
        "install the package with `pip install .` (needs gfortran): " + str(exc)
    ) from exc

_api = _wrap.sph_api  # life cycle, time loop, motion
_data = _wrap.sph_api_data  # configuration, fields, status, utilities


def _names(table: int) -> dict[str, int]:
    """Name -> code of one of the kernel's name tables (``sph_api::name_of``)."""
    out = {}
    for code in range(1, int(_data.name_count(table)) + 1):
        raw = _data.name_of(table, code)
        out[(raw.decode() if isinstance(raw, bytes) else str(raw)).strip()] = code
    return out


# The kernel is the one source of the names: fields and configuration components by code.
_REAL_FIELDS = _names(1)
_INT_FIELDS = _names(2)
_CONFIG_INT = _names(3)
_CONFIG_REAL = _names(4)

STATE_ARRAYS: tuple[str, ...] = (
    "x",
    "z",
    "u",
    "w",
    "rho",
    "p",
    "mass",
    "cs",
    "te",
    "iflag",
    "dudt",
    "dwdt",
    "drhodt",
    "dtedt",
    "xcor",
    "zcor",
    "dudx",
    "dudz",
    "dwdx",
    "dwdz",
    "vort",
    "sps_xx",
    "sps_xz",
    "sps_zz",
    "l11",
    "l12",
    "l21",
    "l22",
    "sps_cdyn",
)
"""Per-particle arrays of the Fortran state (`Solver.field`, `Solver.set_field`); ``sps_cdyn``
is the dynamic SPS coefficient C of the last evaluation (``i_sps = 1``; nu_t = C dl^2 |S|)."""

INT_ARRAYS: frozenset[str] = frozenset({"iflag"})

RIEMANN_ARRAYS: tuple[str, ...] = ("vol", "dvoldt", "dmassdt", "mass_ini")
"""Arrays of a Riemann-solver run (conservative: evolved volume, rates, the mass at t = 0),
readable with `Solver.field` once the solver is initialised with ``i_riemann > 0``."""

_missing = [n for n in STATE_ARRAYS if n not in (_INT_FIELDS if n in INT_ARRAYS else _REAL_FIELDS)]
if _missing:  # pragma: no cover - a build out of step with this module
    raise ImportError(f"the compiled kernel does not know the state arrays {_missing}")


def _status(handle: int) -> tuple[NDArray[np.float64], NDArray[np.int32]]:
    """The state's scalars: see ``sph_api::get_status``."""
    r = np.zeros(8)
    i = np.zeros(8, dtype=np.int32)
    _data.get_status(handle, r, i)
    return r, i


_CODED = re.compile(r"ierr=(\d+): ?(.*)", re.DOTALL)
"""A kernel error message as the wrapper raises it (``fortran/run_f90wrap.py``, ERROR_PREFIX)."""


def _fortran_error(text: str) -> tuple[int, str]:
    """``(ierr, errmsg)`` of a wrapper's ``RuntimeError`` text; an untagged text is code 1."""
    match = _CODED.match(text)
    if match is None:  # raised by f90wrap itself (argument conversion), not by the kernel
        return 1, text
    return int(match[1]), match[2].strip()


def _raise(code: int, message: str, args: tuple[Any, ...]) -> None:
    """Raise the exception of kernel error ``code`` (`errors.FORTRAN_ERRORS`)."""
    cls = FORTRAN_ERRORS.get(code, SolverError)
    if cls is NumericalInstability and args and isinstance(args[0], int):
        r, i = _status(args[0])
        particle = int(i[5])
        raise NumericalInstability(
            f"{message} (t = {r[6]:.6g} s, step {int(i[4])}"
            + (f", particle {particle})" if particle else ")"),
            time=float(r[6]),
            step=int(i[4]),
            particle=particle,
            code=code,
        ) from None
    if cls is NumericalInstability or cls is SolverError:  # no instance to read the time from
        raise SolverError(message, code) from None
    raise cls(message) from None


def _call(func, *args):  # noqa: ANN001, ANN202 - thin wrapper over generated code
    """Call a wrapped Fortran routine and translate its error into an exception.

    The class is chosen by the error code (``ierr``), never by the message. The first argument
    of every instance routine is its handle; the time, step and particle of an instability are
    read from that instance.
    """
    try:
        result = func(*args)
    except RuntimeError as exc:
        code, message = _fortran_error(str(exc).strip())
        _raise(code, message, args)
    # The generated extension also returns the (ierr, errmsg) outputs.
    if isinstance(result, tuple) and len(result) >= 2 and isinstance(result[-1], bytes | str):
        ierr, errmsg = result[-2], result[-1]
        if int(ierr) != 0:
            text = errmsg.decode("ascii", "replace") if isinstance(errmsg, bytes) else errmsg
            _raise(int(ierr), text.strip(), args)
        result = result[:-2]
        return result[0] if len(result) == 1 else (result or None)
    return result


def kernel_defaults() -> dict[str, int | float]:
    """The defaults of every configuration component of the Fortran ``sph_config``."""
    handle = int(_api.api_create())
    try:
        out: dict[str, int | float] = {}
        for name, code in _CONFIG_INT.items():
            out[name] = int(_call(_data.get_config_int, handle, code))
        for name, code in _CONFIG_REAL.items():
            out[name] = float(_call(_data.get_config_real, handle, code))
        return out
    finally:
        _api.api_destroy(handle)


def set_num_threads(n: int) -> None:
    """Set the OpenMP thread count of the kernel."""
    _api.set_num_threads(int(n))


def get_num_threads() -> int:
    """The OpenMP thread count a parallel region of the kernel will use."""
    return int(_api.get_num_threads())


def kernel_values(
    i_kernel: int, h: float, rx: NDArray[np.float64], rz: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Evaluate kernel ``i_kernel`` at pair vectors (rx, rz): returns W, dW/dx, dW/dz."""
    rx = np.ascontiguousarray(rx, dtype=np.float64).ravel()
    rz = np.ascontiguousarray(rz, dtype=np.float64).ravel()
    w = np.zeros_like(rx)
    gx = np.zeros_like(rx)
    gz = np.zeros_like(rx)
    _call(_data.kernel_values, int(i_kernel), float(h), rx.size, rx, rz, w, gx, gz)
    return w, gx, gz
