"""Renders one celldry state with ParaView (run by pvbatch), coloured by the pressure field, on a
white background. Usage: pvbatch render_state.py FILE.pvd OUT.png"""
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, OpenDataFile, Render, ResetCamera,
                             SaveScreenshot, Show)

source, png = sys.argv[1], sys.argv[2]
reader = OpenDataFile(source)
if reader is None:
    sys.exit(f"ParaView cannot open {source}")
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [640, 480]
view.Background = [1, 1, 1]
try:  # ParaView 5.10+: the background is the palette's unless told otherwise
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
display = Show(reader, view)
ColorBy(display, ("POINTS", "pressure"))
display.RescaleTransferFunctionToDataRange(True)
ResetCamera(view)
Render(view)
SaveScreenshot(png, view, ImageResolution=[640, 480])
print(f"rendered {source} to {png}")
