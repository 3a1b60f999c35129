"""The README's ParaView screenshot of a ``--vtk`` series, taken with ParaView's own pvbatch.

    xvfb-run -a pvbatch docs/paraview/screenshot.py runs/dambreak-vtk/particles.pvd \\
        docs/paraview/dambreak_paraview.png

Run with ParaView 5.11 of Debian 12 (``apt-get install paraview python3-paraview xvfb``)
under a virtual X screen; ``python docs/paraview/render.py`` makes the series
(``runs/dambreak-vtk``) first. It opens ``particles.pvd`` with ParaView's PVD reader,
prints the time steps and point arrays it found, and saves the output nearest to
t = 0.14 s drawn as points coloured by the velocity magnitude.
"""

import sys

from paraview.simple import (  # type: ignore[import-not-found]
    ColorBy,
    CreateView,
    GetAnimationScene,
    GetColorTransferFunction,
    GetParaViewVersion,
    GetScalarBar,
    PVDReader,
    Render,
    SaveScreenshot,
    Show,
    Text,
)

pvd, out = sys.argv[1], sys.argv[2]
reader = PVDReader(FileName=pvd)
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
print(f"{pvd}: {len(times)} time steps from {times[0]} to {times[-1]} s; "
      f"point arrays {list(reader.PointData.keys())}")
view = CreateView("RenderView")
view.ViewSize = [1200, 700]
view.Background = [1, 1, 1]
try:  # ParaView >= 5.10 takes the background from the colour palette unless told otherwise
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
GetAnimationScene().UpdateAnimationUsingDataTimeSteps()
t = min(times, key=lambda v: abs(v - 0.14))
view.ViewTime = t
display = Show(reader, view)
display.SetRepresentationType("Points")
display.PointSize = 4
ColorBy(display, ("POINTS", "velocity", "Magnitude"))
lut = GetColorTransferFunction("velocity")
lut.RescaleTransferFunction(0.0, 2.0)
display.SetScalarBarVisibility(view, True)
bar = GetScalarBar(lut, view)
bar.Title, bar.ComponentTitle = "velocity", "magnitude [m/s]"
bar.TitleColor = bar.LabelColor = [0, 0, 0]
version = "{0.major}.{0.minor}".format(GetParaViewVersion())
label = Show(Text(Text=f"ParaView {version}: particles.pvd, time step {times.index(t) + 1} of {len(times)}, "
                       f"t = {t:.3f} s"), view)
label.Color = [0, 0, 0]
label.WindowLocation = "Upper Left Corner"
label.FontSize = 14
view.CameraPosition = [0.3, 0.15, 1.0]
view.CameraFocalPoint = [0.3, 0.15, 0.0]
view.CameraViewUp = [0, 1, 0]
view.CameraParallelProjection = 1
view.CameraParallelScale = 0.19
Render(view)
SaveScreenshot(out, view, ImageResolution=[1200, 700])
print("saved", out)
