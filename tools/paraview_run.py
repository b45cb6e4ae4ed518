"""Opens a porescale run (DIR/run.xdmf) in ParaView with its colours set: particles as spheres
coloured by displacement magnitude, cracks (broken bonds at their midpoints) by mode, walls as
translucent surfaces, intact bonds (hidden at first) by normal stress.

    pvpython tools/paraview_run.py DIR [--screenshot FILE.png] [--time last|first|SECONDS]
                                       [--size 1600x1000] [--bonds] [--no-particles]
    paraview --script=tools/paraview_run.py        (with PORELAB_RUN=DIR in the environment)

Without a display (a server, CI), run pvpython under xvfb-run:
    xvfb-run -a pvpython tools/paraview_run.py DIR --screenshot DIR/cracks.png
The run.xdmf blocks are `particles`, `bonds`, `walls` and `cracks` (docs/outputs.md); the XDMF
reader is ParaView's XDMFReader, which names them so.
"""
import argparse
import os
import sys

from paraview import simple

MODES = {1: ("tensile", (0.85, 0.15, 0.1)), 2: ("shear", (0.1, 0.35, 0.9)), 3: ("both", (0.6, 0.1, 0.7))}


def arguments():
    if os.environ.get("PORELAB_RUN") and len(sys.argv) <= 1:  # the GUI's --script: no arguments
        return argparse.Namespace(run=os.environ["PORELAB_RUN"], screenshot=None, time="last", size="1600x1000", bonds=False,
                                  no_particles=False)
    ap = argparse.ArgumentParser(description="Open a porescale run in ParaView")
    ap.add_argument("run", help="run directory (holding run.xdmf and run.h5)")
    ap.add_argument("--screenshot", help="write a PNG of the view and exit")
    ap.add_argument("--time", default="last", help="last, first or a time in seconds (default last)")
    ap.add_argument("--size", default="1600x1000", help="screenshot size, WIDTHxHEIGHT")
    ap.add_argument("--bonds", action="store_true", help="show the intact bonds")
    ap.add_argument("--no-particles", action="store_true", help="hide the particles (cracks and walls only)")
    return ap.parse_args()


def block(reader, name):
    return simple.ExtractBlock(registrationName=name, Input=reader, Selectors=[f"/Root/{name}"])


def spheres(display, array=None):
    display.SetRepresentationType("Point Gaussian")
    display.ShaderPreset = "Sphere"
    display.ScaleByArray = 1 if array else 0
    if array:
        display.SetScaleArray = ["POINTS", array]
        display.UseScaleFunction = 0
    display.GaussianRadius = 1.0


def main():
    a = arguments()
    xdmf = os.path.abspath(os.path.join(a.run, "run.xdmf"))
    if not os.path.isfile(xdmf):
        sys.exit(f"paraview_run: error: {xdmf} does not exist (a porescale run directory holds run.xdmf)")
    reader = simple.XDMFReader(registrationName=os.path.basename(os.path.abspath(a.run)), FileNames=[xdmf])
    times = list(reader.TimestepValues) or [0.0]
    t = times[-1] if a.time == "last" else times[0] if a.time == "first" else min(times, key=lambda v: abs(v - float(a.time)))
    reader.UpdatePipeline(t)
    view = simple.GetActiveViewOrCreate("RenderView")
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.OrientationAxesVisibility = 1
    scene = simple.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = t

    particles = block(reader, "particles")
    pd = simple.Show(particles, view)
    spheres(pd, "radius")
    simple.ColorBy(pd, ("POINTS", "displacement", "Magnitude"))
    lut = simple.GetColorTransferFunction("displacement")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    pd.SetScalarBarVisibility(view, True)
    _label(simple.GetScalarBar(lut, view), "displacement (m)", "Lower Center")
    has_cracks = _has_block(reader, t, "cracks")
    pd.Opacity = 0.15 if has_cracks else 1.0
    if a.no_particles:
        simple.Hide(particles, view)

    if _has_block(reader, t, "walls"):
        wd = simple.Show(block(reader, "walls"), view)
        simple.ColorBy(wd, None)
        wd.AmbientColor = wd.DiffuseColor = [0.6, 0.6, 0.65]
        wd.Opacity = 0.15

    if _has_block(reader, t, "bonds"):
        bonds = block(reader, "bonds")
        bd = simple.Show(bonds, view)
        simple.ColorBy(bd, ("CELLS", "sigma"))
        simple.GetColorTransferFunction("sigma").ApplyPreset("Cool to Warm", True)
        bd.LineWidth = 2.0
        if not a.bonds:
            simple.Hide(bonds, view)

    if has_cracks:
        cracks = block(reader, "cracks")
        cd = simple.Show(cracks, view)
        ref = max(_mean_radius(reader, t), 1e-12)
        spheres(cd)
        cd.GaussianRadius = 0.3 * ref
        simple.ColorBy(cd, ("POINTS", "mode"))
        mlut = simple.GetColorTransferFunction("mode")
        mlut.InterpretValuesAsCategories = 1
        mlut.Annotations = sum(([str(k), name] for k, (name, _) in MODES.items()), [])
        mlut.IndexedColors = sum((list(rgb) for _, (_, rgb) in MODES.items()), [])
        cd.SetScalarBarVisibility(view, True)
        _label(simple.GetScalarBar(mlut, view), "broken bonds by mode", "Upper Right Corner")

    view.CameraPosition = [1, -1.6, 0.9]
    view.CameraFocalPoint = [0, 0, 0]
    view.CameraViewUp = [0, 0, 1]
    view.ResetCamera(False)
    view.GetActiveCamera().Dolly(1.25)
    simple.Render(view)
    if a.screenshot:
        w, h = (int(v) for v in a.size.lower().split("x"))
        view.ViewSize = [w, h]
        simple.SaveScreenshot(a.screenshot, view, ImageResolution=[w, h], TransparentBackground=0, FontScaling="Do not scale fonts")
        print(f"wrote {a.screenshot} (t = {t:.6g} s)")


def _label(bar, title, where):
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
    bar.TitleFontSize = 16
    bar.LabelFontSize = 14
    bar.ScalarBarLength = 0.3
    bar.WindowLocation = where
    if where == "Lower Center":
        bar.Orientation = "Horizontal"


def _has_block(reader, t, name):
    e = block(reader, name)
    e.UpdatePipeline(t)
    n = e.GetDataInformation().GetNumberOfPoints()
    simple.Delete(e)
    return n > 0


def _mean_radius(reader, t):
    e = block(reader, "particles")
    e.UpdatePipeline(t)
    r = e.PointData["radius"].GetRange() if "radius" in e.PointData.keys() else (0.0, 0.0)
    simple.Delete(e)
    return 0.5 * (r[0] + r[1])


if __name__ == "__main__" or os.environ.get("PORELAB_RUN"):
    main()
