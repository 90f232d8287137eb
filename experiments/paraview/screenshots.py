"""Screenshots of an hrad output folder with ParaView, headless:

    xvfb-run -a pvbatch experiments/paraview/screenshots.py OUT_FOLDER [--size 1200x900]

Writes into OUT_FOLDER/screenshots/ whatever the folder holds:
  mesh_luminance.png      mesh.vtp coloured by radiosity luminance (cell data)
  mesh_rgb.png            mesh.vtp with radiosity as RGB colour (point data, tone-mapped)
  mesh_edges.png          mesh.vtp with element edges
  links.png               links.vtp coloured by transport over the mesh
  discontinuities.png     discontinuities.vtp coloured by order over the mesh
  compare_difference.png  compare.vtm: the difference field of the comparison

Uses pvbatch of Debian's `paraview` package (its own Python, not /usr/bin/python3).
"""

import argparse
import os
import sys

from paraview.simple import (  # noqa: F401 (pvbatch's module)
    Calculator, ColorBy, CreateView, Delete, GetColorTransferFunction, GetDisplayProperties,
    Hide, OpenDataFile, Render, ResetCamera, SaveScreenshot, SetActiveView, Show, XMLMultiBlockDataReader,
    XMLPolyDataReader)


def parse():
    ap = argparse.ArgumentParser(description="Screenshots of an hrad output folder")
    ap.add_argument("folder", help="an hrad solve or compare output folder")
    ap.add_argument("--out", help="screenshot folder (default FOLDER/screenshots)")
    ap.add_argument("--size", default="1200x900", help="image size WIDTHxHEIGHT")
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
    if log:
        lut.UseLogScale = 1
    return lut


def shot(view, path, size):
    Render(view)
    SaveScreenshot(path, view, ImageResolution=size)
    print(f"wrote {path}")


def main():
    a = parse()
    size = [int(x) for x in a.size.lower().split("x")]
    out = a.out or os.path.join(a.folder, "screenshots")
    os.makedirs(out, exist_ok=True)
    mesh_file = os.path.join(a.folder, "mesh.vtp")
    written = 0
    mesh = None
    if os.path.exists(mesh_file):
        mesh = XMLPolyDataReader(FileName=[mesh_file])
        # Luminance of the element radiosity (Rec. 709, as hrad's luminance).
        lum = Calculator(Input=mesh, AttributeType="Cell Data", ResultArrayName="luminance",
                         Function="0.2126*radiosity_X+0.7152*radiosity_Y+0.0722*radiosity_Z")
        v = new_view(size)
        d = Show(lum, v)
        unlit(d)
        lut = color(d, v, "luminance", "CELLS", "radiosity luminance")
        lut.AutomaticRescaleRangeMode = "Never"
        lut.RescaleTransferFunction(0.0, reflector_max(lum, "luminance"))
        camera_from_front(v, mesh)
        shot(v, os.path.join(out, "mesh_luminance.png"), size)
        d.SetRepresentationType("Surface With Edges")
        d.EdgeColor = [0.1, 0.1, 0.1]
        shot(v, os.path.join(out, "mesh_edges.png"), size)
        Delete(v)

        # RGB: the vertex radiosity scaled so that the brightest non-emitting
        # element maps to white, shown directly as colour (MapScalars off;
        # the lamp saturates).
        top = reflector_max(mesh, "radiosity")
        scaled = Calculator(Input=mesh, AttributeType="Point Data", ResultArrayName="rgb",
                            Function="+".join(
                                f"{axis}*(radiosity_{c}*{1.0 / max(top, 1e-30):.9g})^0.4545"
                                for axis, c in (("iHat", "X"), ("jHat", "Y"), ("kHat", "Z"))))
        v = new_view(size)
        d = Show(scaled, v)
        unlit(d)
        ColorBy(d, ("POINTS", "rgb"))
        d.MapScalars = 0
        camera_from_front(v, mesh)
        shot(v, os.path.join(out, "mesh_rgb.png"), size)
        Delete(v)
        written += 3

    for name, array, title, log in (("links", "transport", "transport B_s F", True),
                                    ("discontinuities", "order", "discontinuity order", False)):
        f = os.path.join(a.folder, name + ".vtp")
        if not os.path.exists(f):
            continue
        src = XMLPolyDataReader(FileName=[f])
        v = new_view(size)
        if mesh is not None:
            md = Show(mesh, v)
            md.ColorArrayName = ["POINTS", ""]
            md.DiffuseColor = [0.85, 0.85, 0.85]
            md.Opacity = 0.35
        d = Show(src, v)
        color(d, v, array, "CELLS", title, log=log)
        d.LineWidth = 1.5 if name == "discontinuities" else 0.5
        camera_from_front(v, src if mesh is None else mesh)
        shot(v, os.path.join(out, name + ".png"), size)
        Delete(v)
        written += 1

    vtm = os.path.join(a.folder, "compare.vtm")
    if os.path.exists(vtm):
        src = XMLMultiBlockDataReader(FileName=[vtm])
        v = new_view(size)
        d = Show(src, v)
        src.UpdatePipeline()
        lut = color(d, v, "difference", "CELLS", "difference")
        lut.ApplyPreset("Cool to Warm", True)
        camera_from_front(v, src)
        shot(v, os.path.join(out, "compare_difference.png"), size)
        Delete(v)
        written += 1

    if written == 0:
        sys.exit(f"{a.folder}: no mesh.vtp, links.vtp, discontinuities.vtp or compare.vtm")


if __name__ == "__main__":
    main()
