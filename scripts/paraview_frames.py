"""Open a marea run's frames in ParaView, the particles coloured by pressure.

    pvpython scripts/paraview_frames.py out/dam_break/frames.pvd            # interactive
    pvpython scripts/paraview_frames.py out/dam_break/frames.pvd shot.png   # last frame to PNG

Reads the `frames.pvd` collection (any of the three `output.frame_format` encodings), shows
the points as Point Gaussian splats of one particle spacing, coloured by `p` (Pa) with a
colour bar, in a 2D view. Not run by the tests (ParaView is not installed in CI).
"""
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene,
                             Interact, PVDReader, Render, ResetCamera, SaveScreenshot, Show)

if len(sys.argv) < 2:
    sys.exit(__doc__)
reader = PVDReader(FileName=sys.argv[1])
view = GetActiveViewOrCreate("RenderView")
display = Show(reader, view)
display.SetRepresentationType("Point Gaussian")
ColorBy(display, ("POINTS", "p"))
display.RescaleTransferFunctionToDataRange(True, False)
display.SetScalarBarVisibility(view, True)
view.InteractionMode = "2D"
ResetCamera()
if len(sys.argv) > 2:
    GetAnimationScene().AnimationTime = reader.TimestepValues[-1] if reader.TimestepValues else 0.0
    Render()
    SaveScreenshot(sys.argv[2], view)
else:
    Render()
    Interact()
