"""Lazy re-exports for the package faces: a name is imported from its module when first asked for.

`pysph_driver` and the subpackages whose modules load the compiled kernel (`solver`, `run`) or
xarray (`netcdf.datasets`) list their public names in ``__all__`` without importing those modules:
``import pysph_driver.gauges`` must not load the kernel, and ``sphdrive --help`` stays fast.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module
from typing import Any


def lazy_exports(package: str, table: dict[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Module ``__getattr__`` and ``__dir__`` for `package`, whose public names live in `table`.

    Parameters
    ----------
    package
        The ``__name__`` of the package.
    table
        Public name -> the module (relative to `package`, e.g. ``".core"``) that defines it.
    """

    def __getattr__(name: str) -> Any:
        if name not in table:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(table[name], package), name)
        setattr(import_module(package), name, value)  # later look-ups skip __getattr__
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(import_module(package))) | set(table))

    return __getattr__, __dir__
