"""Draw a ``--vtk`` series with the vtk package alone, off screen (no ParaView, no display).

    python docs/paraview/render.py                    # runs the dam break with --vtk, then renders
    python docs/paraview/render.py --run runs/db-vtk  # renders an existing series

The dam break of ``inputs/dambreak.txt`` is run to t = 0.3 s with ``--vtk`` (about a
minute on 2 cores); three of its VTP files, read back with VTK's own reader
(`pysph_driver.paraview.series.read_vtp`), are drawn as points coloured by the particle speed
|velocity|, the boundary particles in grey, into ``docs/paraview/dambreak_vtk.png``.
It needs an OpenGL that works without a display: the vtk wheels fall back to EGL
(Mesa's software renderer here) or OSMesa.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]


def _points(xyz: np.ndarray, scalars: np.ndarray | None = None) -> object:
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkPolyData
    from vtkmodules.vtkFiltersGeneral import vtkVertexGlyphFilter

    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(xyz), deep=True))
    poly = vtkPolyData()
    poly.SetPoints(pts)
    if scalars is not None:
        arr = numpy_to_vtk(np.ascontiguousarray(scalars), deep=True)
        arr.SetName("speed")
        poly.GetPointData().SetScalars(arr)
    glyphs = vtkVertexGlyphFilter()
    glyphs.SetInputData(poly)
    glyphs.Update()
    return glyphs.GetOutput()


def render(run_dir: Path, out: Path, times: tuple[float, ...] = (0.0, 0.15, 0.3)) -> Path:
    """Draw the outputs of ``run_dir/particles.pvd`` nearest to ``times`` side by side into ``out``."""
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL back end)
    from vtkmodules.vtkIOImage import vtkPNGWriter
    from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor
    from vtkmodules.vtkRenderingCore import (
        vtkActor,
        vtkColorTransferFunction,
        vtkPolyDataMapper,
        vtkRenderer,
        vtkRenderWindow,
        vtkTextActor,
        vtkWindowToImageFilter,
    )

    from pysph_driver.paraview.series import KIND_FLUID, PVD_NAME, read_pvd, read_vtp

    entries = read_pvd(run_dir / PVD_NAME)
    chosen = [min(entries, key=lambda e, t=t: abs(e[0] - t)) for t in times]
    speed_max = 2.0  # m/s: the surge front of the 0.1 m x 0.2 m column reaches ~2 (sqrt(2 g 0.2))
    lut = vtkColorTransferFunction()
    for value, rgb in ((0.0, (0.05, 0.15, 0.55)), (0.5, (0.1, 0.55, 0.85)), (1.0, (0.3, 0.8, 0.55)),
                       (1.5, (0.95, 0.85, 0.2)), (2.0, (0.85, 0.15, 0.1))):
        lut.AddRGBPoint(value, *rgb)
    window = vtkRenderWindow()
    window.SetOffScreenRendering(1)
    n = len(chosen)
    width, height = 520, 300
    window.SetSize(width * n, height + 90)
    for i, (time, name) in enumerate(chosen):
        data = read_vtp(run_dir / name)
        fluid = data["kind"] == KIND_FLUID
        renderer = vtkRenderer()
        renderer.SetViewport(i / n, 90 / (height + 90), (i + 1) / n, 1.0)
        renderer.SetBackground(1.0, 1.0, 1.0)
        for mask, scalars in ((~fluid, None), (fluid, np.linalg.norm(data["velocity"][fluid], axis=1))):
            mapper = vtkPolyDataMapper()
            mapper.SetInputData(_points(data["points"][mask], scalars))
            actor = vtkActor()
            actor.SetMapper(mapper)
            if scalars is None:
                mapper.ScalarVisibilityOff()
                actor.GetProperty().SetColor(0.45, 0.45, 0.45)
            else:
                mapper.SetLookupTable(lut)
                mapper.SetScalarRange(0.0, speed_max)
            actor.GetProperty().SetPointSize(3.0)
            renderer.AddActor(actor)
        label = vtkTextActor()
        label.SetInput(f"{name}   t = {time:.3f} s")
        label.GetTextProperty().SetColor(0.1, 0.1, 0.1)
        label.GetTextProperty().SetFontSize(15)
        label.SetPosition(10, height - 24)
        renderer.AddViewProp(label)
        camera = renderer.GetActiveCamera()
        camera.ParallelProjectionOn()
        camera.SetFocalPoint(0.3, 0.15, 0.0)
        camera.SetPosition(0.3, 0.15, 1.0)
        camera.SetViewUp(0.0, 1.0, 0.0)
        camera.SetParallelScale(0.19)  # the whole 0.6 m x 0.3 m box
        window.AddRenderer(renderer)
    bar_renderer = vtkRenderer()
    bar_renderer.SetViewport(0.0, 0.0, 1.0, 90 / (height + 90))
    bar_renderer.SetBackground(1.0, 1.0, 1.0)
    bar = vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetOrientationToHorizontal()
    bar.SetTitle("fluid particle speed |velocity| [m/s]; grey: boundary particles")
    bar.SetNumberOfLabels(5)
    bar.SetLabelFormat("%.1f")
    bar.UnconstrainedFontSizeOn()
    bar.SetPosition(0.1, 0.05)
    bar.SetWidth(0.8)
    bar.SetHeight(0.9)
    for prop in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
        prop.SetColor(0.1, 0.1, 0.1)
        prop.ItalicOff()
        prop.ShadowOff()
        prop.SetFontSize(14)
    bar_renderer.AddViewProp(bar)
    window.AddRenderer(bar_renderer)
    window.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.Update()
    writer = vtkPNGWriter()
    writer.SetFileName(str(out))
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, default=None, help="an existing run directory with particles.pvd")
    parser.add_argument("-o", "--output", type=Path, default=HERE / "dambreak_vtk.png")
    args = parser.parse_args(argv)
    run_dir = args.run
    if run_dir is None:
        from pysph_driver.run.runner import run_case

        run_dir = REPO / "runs" / "dambreak-vtk"
        run_case(REPO / "inputs" / "dambreak.txt", run_dir, tmax=0.3, overwrite=True, vtk=True,
                 progress=False)
    print(render(run_dir, args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
