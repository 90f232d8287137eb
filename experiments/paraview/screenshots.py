"""Screenshots of an hrad output folder with ParaView, headless:

    xvfb-run -a pvbatch experiments/paraview/screenshots.py OUT_FOLDER [--size 1200x900]

Writes into OUT_FOLDER/screenshots/ whatever the folder holds:
  mesh_luminance.png      mesh.vtp coloured by radiosity luminance (cell data)
  mesh_rgb.png            mesh.vtp with radiosity as RGB colour (point data, tone-mapped, clamped)
  mesh_edges.png          mesh.vtp with element edges
  links.png               links.vtp coloured by transport over the mesh: the strongest links
                          by transport (--links N, default 500), or the links received by
                          element --element ID (receiver_id = mesh.vtp's element_id)
  discontinuities.png     discontinuities.vtp coloured by order over the mesh
  compare_difference.png  compare.vtm: the difference field of the comparison
and OUT_FOLDER/hrad.pvsm, a ParaView state that opens mesh, links and
discontinuities coloured as in the screenshots (paraview --state=OUT_FOLDER/hrad.pvsm).
Every view has the same camera, framed on mesh.vtp.

Uses pvbatch of Debian's `paraview` package (its own Python, not /usr/bin/python3).
"""

import argparse
import os
import sys

from paraview.simple import (  # noqa: F401 (pvbatch's module)
    Calculator, ColorBy, CreateView, Delete, GetColorTransferFunction, GetDisplayProperties,
    Hide, OpenDataFile, Render, ResetCamera, SaveScreenshot, SaveState, SetActiveView, Show,
    Threshold, XMLMultiBlockDataReader, XMLPolyDataReader)


def parse():
    ap = argparse.ArgumentParser(description="Screenshots of an hrad output folder")
    ap.add_argument("folder", help="an hrad solve or compare output folder")
    ap.add_argument("--out", help="screenshot folder (default FOLDER/screenshots)")
    ap.add_argument("--size", default="1200x900", help="image size WIDTHxHEIGHT")
    ap.add_argument("--links", type=int, default=500,
                    help="links.png shows the N links of largest transport (0 = all)")
    ap.add_argument("--element", type=int, default=None,
                    help="links.png shows the links received by element ID (receiver_id = mesh.vtp element_id)")
    return ap.parse_args()


def new_view(size):
    v = CreateView("RenderView")
    v.ViewSize = size
    v.Background = [1, 1, 1]
    try:
        v.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    v.OrientationAxesVisibility = 0
    SetActiveView(v)
    return v


def camera_from_front(view, source):
    """Look along +z at the scene (the Cornell box camera's direction)."""
    # ParaView resets the camera on a view's first render: render once
    # first, so that every view keeps the camera set here.
    Render(view)
    source.UpdatePipeline()
    b = source.GetDataInformation().GetBounds()
    c = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    d = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
    view.CameraPosition = [c[0], c[1], c[2] - 2.2 * d]
    view.CameraFocalPoint = c
    view.CameraViewUp = [0, 1, 0]
    view.CameraViewAngle = 35


def reflector_max(source, array):
    """The 99th percentile of `array` (its largest component) over the
    non-emitting cells, so that the colour scale shows the reflected light,
    not the lamp and the hot spot beside it."""
    import numpy as np
    from paraview import servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy
    data = servermanager.Fetch(source)
    a = data.GetCellData().GetArray(array)
    e = data.GetCellData().GetArray("emission")
    if a is None:
        return 1.0
    v = vtk_to_numpy(a)
    v = v.max(axis=1) if v.ndim == 2 else v
    if e is not None:
        em = vtk_to_numpy(e).max(axis=1)
        if (em == 0).any():
            v = v[em == 0]
    return float(np.percentile(v, 99)) if len(v) else 1.0


def unlit(display):
    """Radiosity is exitance, the same from every direction: show it flat."""
    display.Ambient = 1.0
    display.Diffuse = 0.0


def color(display, view, array, kind, title, log=False):
    ColorBy(display, (kind, array))
    lut = GetColorTransferFunction(array)
    lut.ApplyPreset("Inferno (matplotlib)", True)
    display.RescaleTransferFunctionToDataRange(True, False)
    display.SetScalarBarVisibility(view, True)
    bar = display.GetScalarBar(view) if hasattr(display, "GetScalarBar") else None
    if bar is not None:
        bar.Title = title
        bar.ComponentTitle = ""
        bar.TitleColor = bar.LabelColor = [0, 0, 0]
        bar.TitleFontSize = 18
        bar.LabelFontSize = 16
        bar.DrawTickLabels = 1
        bar.AddRangeLabels = 1
        bar.RangeLabelFormat = "%-#.3g"
        bar.ScalarBarLength = 0.5
    if log:
        lut.UseLogScale = 1
    return lut


def shot(view, path, size):
    Render(view)
    SaveScreenshot(path, view, ImageResolution=size)
    print(f"wrote {path}")


def fetch_cells(source, array):
    """Cell array `array` of `source` as numpy (None when absent)."""
    from paraview import servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy
    a = servermanager.Fetch(source).GetCellData().GetArray(array)
    return None if a is None else vtk_to_numpy(a)


def luminance_of(source, array, name):
    """Rec. 709 luminance of RGB `array` as cell array `name`."""
    return Calculator(Input=source, AttributeType="Cell Data", ResultArrayName=name,
                      Function=f"0.2126*{array}_X+0.7152*{array}_Y+0.0722*{array}_Z")


def chosen_links(links, count, element):
    """The links of one receiving element, or the `count` of largest
    transport luminance: 151k lines of a Cornell box are a black hairball."""
    lum = luminance_of(links, "transport", "transport_luminance")
    if element is not None:
        return Threshold(Input=lum, Scalars=["CELLS", "receiver_id"],
                         LowerThreshold=element, UpperThreshold=element,
                         ThresholdMethod="Between"), f"links received by element {element}"
    v = fetch_cells(lum, "transport_luminance")
    if v is None or count <= 0 or len(v) <= count:
        return lum, "all links"
    import numpy as np
    cut = float(np.sort(v)[-count])
    return Threshold(Input=lum, Scalars=["CELLS", "transport_luminance"], LowerThreshold=cut,
                     UpperThreshold=float(v.max()), ThresholdMethod="Between"), \
        f"the {count} links of largest transport"


def main():
    a = parse()
    size = [int(x) for x in a.size.lower().split("x")]
    out = a.out or os.path.join(a.folder, "screenshots")
    os.makedirs(out, exist_ok=True)
    mesh_file = os.path.join(a.folder, "mesh.vtp")
    written = 0
    mesh = None
    frame = None  # one camera for every view
    if os.path.exists(mesh_file):
        mesh = XMLPolyDataReader(FileName=[mesh_file])
        frame = mesh
        # hrad writes `luminance` (Rec. 709); older folders get it computed.
        lum = mesh if fetch_cells(mesh, "luminance") is not None else \
            luminance_of(mesh, "radiosity", "luminance")
        v = new_view(size)
        d = Show(lum, v)
        unlit(d)
        lut = color(d, v, "luminance", "CELLS", "radiosity luminance (W/m^2)")
        lut.AutomaticRescaleRangeMode = "Never"
        lut.RescaleTransferFunction(0.0, reflector_max(lum, "luminance"))
        camera_from_front(v, frame)
        shot(v, os.path.join(out, "mesh_luminance.png"), size)
        d.SetRepresentationType("Surface With Edges")
        d.EdgeColor = [0.1, 0.1, 0.1]
        shot(v, os.path.join(out, "mesh_edges.png"), size)
        Delete(v)

        # RGB: the vertex radiosity scaled so that the brightest non-emitting
        # element maps to white, gamma 1/2.2, clamped to [0, 1] (shown
        # directly as colour, MapScalars off: unclamped values wrap and the
        # lamp would turn magenta).
        top = reflector_max(mesh, "radiosity")
        scaled = Calculator(Input=mesh, AttributeType="Point Data", ResultArrayName="rgb",
                            Function="+".join(
                                f"{axis}*min(1,(radiosity_{c}*{1.0 / max(top, 1e-30):.9g})^0.4545)"
                                for axis, c in (("iHat", "X"), ("jHat", "Y"), ("kHat", "Z"))))
        v = new_view(size)
        d = Show(scaled, v)
        unlit(d)
        ColorBy(d, ("POINTS", "rgb"))
        d.MapScalars = 0
        camera_from_front(v, frame)
        shot(v, os.path.join(out, "mesh_rgb.png"), size)
        Delete(v)
        written += 3

    state = new_view(size)  # the view saved as hrad.pvsm
    if mesh is not None:
        sd = Show(lum, state)
        unlit(sd)
        color(sd, state, "luminance", "CELLS", "radiosity luminance (W/m^2)")
    for name, array, title, log in (("links", "transport_luminance", "transport B_s F", True),
                                    ("discontinuities", "order", "discontinuity order", False)):
        f = os.path.join(a.folder, name + ".vtp")
        if not os.path.exists(f):
            continue
        src = XMLPolyDataReader(FileName=[f])
        if frame is None:
            frame = src
        label = ""
        if name == "links":
            src, label = chosen_links(src, a.links, a.element)
        v = new_view(size)
        if mesh is not None:
            md = Show(mesh, v)
            md.ColorArrayName = ["POINTS", ""]
            md.DiffuseColor = [0.85, 0.85, 0.85]
            md.Opacity = 0.35
        d = Show(src, v)
        color(d, v, array, "CELLS", title + (f" ({label})" if label else ""), log=log)
        d.LineWidth = 1.5 if name == "discontinuities" else 1.0
        camera_from_front(v, frame)
        shot(v, os.path.join(out, name + ".png"), size)
        Delete(v)
        sd = Show(src, state)
        color(sd, state, array, "CELLS", title, log=log)
        sd.LineWidth = 1.5
        written += 1

    vtm = os.path.join(a.folder, "compare.vtm")
    if os.path.exists(vtm):
        src = XMLMultiBlockDataReader(FileName=[vtm])
        v = new_view(size)
        d = Show(src, v)
        src.UpdatePipeline()
        lut = color(d, v, "difference", "CELLS", "difference (method - reference)")
        lut.ApplyPreset("Cool to Warm", True)
        camera_from_front(v, frame or src)
        shot(v, os.path.join(out, "compare_difference.png"), size)
        Delete(v)
        written += 1

    if written == 0:
        sys.exit(f"{a.folder}: no mesh.vtp, links.vtp, discontinuities.vtp or compare.vtm")
    if frame is not None:
        camera_from_front(state, frame)
        SetActiveView(state)
        pvsm = os.path.join(a.folder, "hrad.pvsm")
        SaveState(pvsm)
        print(f"wrote {pvsm}")


if __name__ == "__main__":
    main()
