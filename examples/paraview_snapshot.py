"""Show a run's VTK export in ParaView: member spheres as glyphs, contacts as tubes whose
radius follows the normal force, the box as a wireframe.

    rockshear export-vtk results/runs/campaign/C/100kPa/seed1.nc -o vtk_run
    pvpython examples/paraview_snapshot.py vtk_run --snapshot 2 --png snapshot.png

In the ParaView GUI, the Python shell can import this file and call show_snapshot(folder).

The folder holds spheres.pvd, contacts.pvd and box.pvd (rockshear.export.vtk); the time of
the series is the shear strain reached. Only ParaView's own Python (paraview.simple).
"""

import argparse
import os

from paraview import simple as pv


def show_snapshot(folder, snapshot=None, png=None, tube_radius=0.0008, tube_factor=6.0):
    view = pv.GetActiveViewOrCreate("RenderView")
    spheres = pv.PVDReader(registrationName="spheres", FileName=os.path.join(folder, "spheres.pvd"))
    # a glyph sphere has radius 0.5: scale by the radius x 2 to draw each member sphere
    glyph = pv.Glyph(registrationName="member spheres", Input=spheres, GlyphType="Sphere")
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = 2.0
    glyph.GlyphMode = "All Points"
    glyph.OrientationArray = ["POINTS", "No orientation array"]
    glyph.GlyphType.ThetaResolution = 16
    glyph.GlyphType.PhiResolution = 12
    shown = pv.Show(glyph, view)
    pv.ColorBy(shown, ("POINTS", "layer"))
    shown.Opacity = 0.35  # the force chains show through

    contacts = pv.PVDReader(
        registrationName="contacts", FileName=os.path.join(folder, "contacts.pvd")
    )
    # every contact line has two points of its own carrying its normal force
    tubes = pv.Tube(registrationName="force chains", Input=contacts)
    tubes.Scalars = ["POINTS", "normal_force"]
    tubes.VaryRadius = "By Scalar"
    tubes.Radius = tube_radius
    tubes.RadiusFactor = tube_factor
    tubes.NumberofSides = 10
    chains = pv.Show(tubes, view)
    pv.ColorBy(chains, ("POINTS", "normal_force"))
    chains.SetScalarBarVisibility(view, True)

    box_file = os.path.join(folder, "box.pvd")
    if os.path.exists(box_file):  # left out when the run names no box geometry
        box = pv.Show(pv.PVDReader(registrationName="box", FileName=box_file), view)
        box.SetRepresentationType("Wireframe")
        box.AmbientColor = box.DiffuseColor = [0.2, 0.2, 0.2]

    pv.GetAnimationScene().UpdateAnimationUsingDataTimeSteps()
    if snapshot is not None:
        view.ViewTime = spheres.TimestepValues[snapshot]
    view.CameraPosition = [-0.6, -0.9, 0.5]  # from the x = 0, y = 0 corner, a little above
    view.CameraViewUp = [0.0, 0.0, 1.0]
    pv.ResetCamera(view)
    pv.Render(view)
    if png:
        pv.SaveScreenshot(png, view, ImageResolution=[1600, 1200])
    return view


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", help="a VTK export folder (spheres.pvd, contacts.pvd, box.pvd)")
    parser.add_argument("--snapshot", type=int, help="snapshot index to show (default: first)")
    parser.add_argument("--png", help="save a screenshot there instead of only rendering")
    args = parser.parse_args(argv)
    show_snapshot(args.folder, args.snapshot, args.png)


if __name__ == "__main__":
    main()
