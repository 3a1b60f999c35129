"""The ParaView time series of a run's particles: one VTP file per output and a PVD collection.

:mod:`.series` writes them (`VtkSeries`, during a run or from PART files with ``sphdrive
convert --vtk``) and reads them back (`read_pvd`, `read_vtp`) with Kitware's VTK package (the
``vtk`` extra; `require_vtk` says how to install it when it is missing).
"""

from __future__ import annotations

from .series import PVD_NAME, VtkSeries, read_pvd, read_vtp, require_vtk

__all__ = ["PVD_NAME", "VtkSeries", "read_pvd", "read_vtp", "require_vtk"]
