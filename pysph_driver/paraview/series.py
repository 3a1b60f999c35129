"""ParaView time series of the particles: one VTP file per output and a PVD collection.

Each output (the initial state ``IPART``, every ``PART_####`` and the final
``EPART``) becomes ``<name>.vtp``, a VTK XML PolyData file of one vertex per
particle, and ``particles.pvd`` lists them with their simulated times, so that
ParaView (File > Open ``particles.pvd``) shows the run as one dataset with a
time axis. The files are written with Kitware's ``vtk`` package (the library
ParaView itself is built on), as raw appended binary data, zlib-compressed.

Layout of a VTP file (every array float64 unless said otherwise, particles in
SPHysics order: boundaries first, then fluid):

* points: ``(x, z, 0)`` [m]; the flume's vertical z is VTK's second axis, so
  ParaView's default view (looking down -Z) shows the flume upright;
* point data: ``velocity`` ``(u, w, 0)`` [m/s], ``density`` [kg/m3],
  ``pressure`` [Pa], ``mass`` [kg/m], ``kind`` (int32: 1 fixed boundary,
  2 forced-moving boundary, 3 floating body, 4 fluid; the codes of the kernel's
  ``sph_types``), ``id`` (int32: the SPHysics particle number, 1-based) and
  ``vorticity`` [1/s] when the run writes VORT files (``i_vort = 1``);
* field data: ``TimeValue`` (the simulated time [s], which ParaView shows for a
  single file too).

Every file is written atomically (a hidden temporary file renamed over the
final name), so a reader never sees half a file; the PVD is rewritten after
each VTP, so it lists only complete files.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

from ..errors import LegacyFormatError, MissingDependencyError
from ..legacy._common import atomic_write_text
from ..particles import ParticleSet

__all__ = [
    "KIND_FIXED",
    "KIND_FLOATING",
    "KIND_FLUID",
    "KIND_MOVING",
    "PVD_NAME",
    "VtkSeries",
    "particle_kinds",
    "read_pvd",
    "read_vtp",
    "require_vtk",
    "vtp_name",
    "write_pvd",
    "write_vtp",
]

PVD_NAME = "particles.pvd"
"""The collection file of a run's VTP files."""

KIND_FIXED, KIND_MOVING, KIND_FLOATING, KIND_FLUID = 1, 2, 3, 4
"""Particle classes, as ``kind_fixed .. kind_fluid`` of ``fortran/sph_types.f90``."""


def require_vtk() -> None:
    """Raise `MissingDependencyError` unless the ``vtk`` package can be imported."""
    try:
        import vtkmodules.vtkIOXML  # noqa: F401
    except ImportError:
        raise MissingDependencyError(
            "the VTK outputs (--vtk) need the vtk package: pip install 'sphdrive[vtk]' (or pip install vtk)"
        ) from None


def vtp_name(output: str) -> str:
    """The VTP file of an output: ``PART_0001`` -> ``PART_0001.vtp``."""
    return f"{output}.vtp"


def particle_kinds(particles: ParticleSet) -> NDArray[np.int32]:
    """The class of every particle from the SPHysics index ranges (`KIND_FIXED` .. `KIND_FLUID`)."""
    kind = np.full(particles.np, KIND_FLUID, dtype=np.int32)
    kind[: particles.nb] = KIND_FLOATING
    kind[: particles.nbfm] = KIND_MOVING
    kind[: particles.nbf] = KIND_FIXED
    return kind


def _polydata(particles: ParticleSet, time: float, vorticity: NDArray[np.float64] | None) -> object:
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData

    n = particles.np
    zeros = np.zeros(n)

    def array(name: str, values: NDArray, vtk_type: int | None = None) -> object:
        arr = numpy_to_vtk(np.ascontiguousarray(values), deep=True, array_type=vtk_type)
        arr.SetName(name)
        return arr

    points = vtkPoints()
    points.SetDataTypeToDouble()
    points.SetData(numpy_to_vtk(np.column_stack([particles.x, particles.z, zeros]), deep=True))
    verts = vtkCellArray()
    # One vertex cell per particle: offsets 0..n, connectivity 0..n-1 (64-bit ids).
    from vtkmodules.util.numpy_support import numpy_to_vtkIdTypeArray

    verts.SetData(
        numpy_to_vtkIdTypeArray(np.arange(n + 1, dtype=np.int64), deep=True),
        numpy_to_vtkIdTypeArray(np.arange(n, dtype=np.int64), deep=True),
    )
    poly = vtkPolyData()
    poly.SetPoints(points)
    poly.SetVerts(verts)
    pd = poly.GetPointData()
    velocity = array("velocity", np.column_stack([particles.u, particles.w, zeros]))
    pd.AddArray(velocity)
    pd.SetActiveVectors("velocity")
    for name, values in (("density", particles.rho), ("pressure", particles.p), ("mass", particles.mass)):
        pd.AddArray(array(name, values))
    pd.AddArray(array("kind", particle_kinds(particles)))
    pd.AddArray(array("id", np.arange(1, n + 1, dtype=np.int32)))
    if vorticity is not None:
        vort = np.asarray(vorticity, dtype=np.float64)
        if vort.shape != (n,):
            raise ValueError(f"vorticity has shape {vort.shape}, expected ({n},)")
        pd.AddArray(array("vorticity", vort))
    pd.SetActiveScalars("pressure")
    poly.GetFieldData().AddArray(array("TimeValue", np.array([float(time)])))
    return poly


def write_vtp(
    path: str | os.PathLike[str],
    particles: ParticleSet,
    time: float,
    vorticity: NDArray[np.float64] | None = None,
) -> Path:
    """Write one output's particles as a VTK XML PolyData file, atomically.

    Parameters
    ----------
    path
        The ``.vtp`` file (replaced if present).
    particles
        The particles (SPHysics order).
    time
        Simulated time [s], stored as the field array ``TimeValue``.
    vorticity
        Per-particle vorticity [1/s] (VORT_####), if any.
    """
    require_vtk()
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    target = Path(path)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    writer = vtkXMLPolyDataWriter()
    writer.SetInputData(_polydata(particles, time, vorticity))
    writer.SetFileName(str(tmp))
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    writer.SetCompressorTypeToZLib()
    writer.SetHeaderTypeToUInt64()
    try:
        if writer.Write() != 1 or not tmp.is_file():
            raise OSError(0, "the VTK writer failed", str(target))
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target


def write_pvd(path: str | os.PathLike[str], entries: Sequence[tuple[float, str]]) -> Path:
    """Write a ParaView collection of ``(time, file name)`` entries (names relative to ``path``), atomically.

    Times are written with 17 significant digits (round-trip exact).
    """
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        "  <Collection>",
    ]
    for time, name in entries:
        lines.append(f'    <DataSet timestep="{float(time):.17g}" group="" part="0" file={quoteattr(name)}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    return atomic_write_text(path, "\n".join(lines))


def read_pvd(path: str | os.PathLike[str]) -> list[tuple[float, str]]:
    """The ``(time, file name)`` entries of a PVD collection, in file order."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(path).getroot()
        return [(float(d.attrib["timestep"]), d.attrib["file"]) for d in root.iter("DataSet")]
    except (ET.ParseError, KeyError, ValueError) as exc:
        raise LegacyFormatError(Path(path), 0, f"not a readable PVD collection ({exc})") from None


def read_vtp(path: str | os.PathLike[str]) -> dict[str, NDArray]:
    """Read a VTP file of `write_vtp` back with VTK's reader: ``points`` (n, 3) and every array by name.

    Field arrays (``TimeValue``) are included under their names.
    """
    require_vtk()
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    poly = reader.GetOutput()
    if poly is None or poly.GetPoints() is None:
        raise LegacyFormatError(Path(path), 0, "not a readable VTK PolyData file")
    out: dict[str, NDArray] = {"points": vtk_to_numpy(poly.GetPoints().GetData()).copy()}
    for data in (poly.GetPointData(), poly.GetFieldData()):
        for i in range(data.GetNumberOfArrays()):
            arr = data.GetAbstractArray(i)
            out[arr.GetName()] = vtk_to_numpy(arr).copy()
    out["n_verts"] = np.array(poly.GetNumberOfVerts())
    return out


@dataclass
class VtkSeries:
    """The VTK time series of one directory: VTP files and the PVD that lists them.

    ``entries`` are the ``(time, file name)`` pairs so far (a resumed run starts from those
    of its checkpoint); ``record`` is called with the names of the files about to be
    written (the run directory's `Manifest.add`).
    """

    directory: Path
    entries: list[tuple[float, str]] = field(default_factory=list)
    record: Callable[[list[str]], None] | None = None

    def task(
        self, output: str, time: float, particles: ParticleSet, vorticity: NDArray[np.float64] | None = None
    ) -> Callable[[], None]:
        """Add ``output``'s entry now; the callable returned writes its VTP file and the PVD.

        The entry is added at once (in the caller's thread, in output order); the files
        are written when the callable runs (in the output thread of a run).
        """
        name = vtp_name(output)
        self.entries.append((float(time), name))
        entries = list(self.entries)

        def write() -> None:
            if self.record is not None:
                self.record([name, PVD_NAME])
            write_vtp(Path(self.directory) / name, particles, time, vorticity)
            write_pvd(Path(self.directory) / PVD_NAME, entries)

        return write

    @property
    def last_time(self) -> float | None:
        """The time of the last entry (``None`` before the first)."""
        return self.entries[-1][0] if self.entries else None
