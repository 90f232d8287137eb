"""Screenshots of an hrad output folder with ParaView, headless:

    xvfb-run -a pvbatch experiments/paraview/screenshots.py OUT_FOLDER [--size 1200x900]

Writes into OUT_FOLDER/screenshots/ whatever the folder holds:
  mesh_luminance.png      mesh.vtp coloured by radiosity luminance (cell data)
  mesh_rgb.png            mesh.vtp with radiosity as RGB colour (point data, tone-mapped, clamped)
  mesh_edges.png          mesh.vtp with element edges
  links.png               links.vtp: the links received by element --element ID (receiver_id
                          = mesh.vtp's element_id; default the leaf receiving the most),
                          coloured by transport luminance (log scale) over the mesh
  links_strongest.png     the --links N (default 500) links of largest transport
  discontinuities.png     discontinuities.vtp coloured by order (D0, D1, D2) over the mesh
  compare_difference.png  compare.vtm: the luminance of the difference field on the method's mesh
Every colour map has a legend with its title, unit and numbers.
and OUT_FOLDER/hrad.pvsm, a ParaView state that opens mesh, links and
discontinuities coloured as in the screenshots (paraview --state=OUT_FOLDER/hrad.pvsm).
Every view has the same camera, framed on mesh.vtp.

Uses pvbatch of Debian's `paraview` package (its own Python, not /usr/bin/python3).
"""

import argparse
import os
import sys

from paraview.simple import (  # noqa: F401 (pvbatch's module)
    Calculator, ColorBy, CreateView, Delete, GetColorTransferFunction, GetScalarBar, Render,
    SaveScreenshot, SaveState, SetActiveView, Show, Threshold, XMLMultiBlockDataReader,
    XMLPolyDataReader)


def parse():
    ap = argparse.ArgumentParser(description="Screenshots of an hrad output folder")
    ap.add_argument("folder", help="an hrad solve or compare output folder")
    ap.add_argument("--out", help="screenshot folder (default FOLDER/screenshots)")
    ap.add_argument("--size", default="1200x900", help="image size WIDTHxHEIGHT")
    ap.add_argument("--links", type=int, default=500,
                    help="links_strongest.png shows the N links of largest transport (0 = all)")
    ap.add_argument("--element", type=int, default=None,
                    help="links.png shows the links received by element ID (receiver_id = mesh.vtp "
                         "element_id); default the leaf that receives the most")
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


def legend(lut, view, title, discrete=False, at=(0.86, 0.12, 0.76)):
    """A colour legend with a title and numbered ticks, black on the white
    background (ParaView's default palette draws it white)."""
    bar = GetScalarBar(lut, view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = [0, 0, 0]
    bar.LabelColor = [0, 0, 0]
    bar.TitleFontSize = 20
    bar.LabelFontSize = 18
    bar.TitleBold = 0
    bar.WindowLocation = "Any Location"
    bar.Orientation = "Vertical"
    bar.Position = [at[0], at[1]]
    bar.ScalarBarLength = at[2]
    bar.ScalarBarThickness = 20
    bar.HorizontalTitle = 0
    if discrete:
        bar.DrawTickLabels = 0
        bar.AddRangeLabels = 0
        bar.DrawAnnotations = 1
        bar.TextPosition = "Ticks left/bottom, annotations right/top"
    else:
        bar.DrawTickLabels = 1
        bar.DrawTickMarks = 1
        bar.AutomaticLabelFormat = 0
        bar.LabelFormat = "%-#.3g"
        bar.AddRangeLabels = 1
        bar.RangeLabelFormat = "%-#.3g"
    bar.Visibility = 1
    return bar


def color(display, view, array, kind, title, log=False, preset="Inferno (matplotlib)",
          categories=None, value_range=None, at=(0.86, 0.12, 0.76)):
    """Colour `display` by `array` with a legend at `at` (x, y, length as
    fractions of the view). `categories` ((value, label) pairs) makes the map
    discrete, one colour per integer value."""
    ColorBy(display, (kind, array))
    lut = GetColorTransferFunction(array)
    # One colour map per array name, shared by every view: start afresh (a
    # second log mapping of the control points would distort the first).
    lut.UseLogScale = 0
    lut.ApplyPreset(preset, True)
    if categories:
        lut.InterpretValuesAsCategories = 1
        lut.Annotations = [x for v, label in categories for x in (str(v), label)]
        cmap = [(0.85, 0.37, 0.0), (0.0, 0.45, 0.70), (0.80, 0.47, 0.65), (0.0, 0.62, 0.45)]
        lut.IndexedColors = [c for i in range(len(categories)) for c in cmap[i % len(cmap)]]
    else:
        lut.AutomaticRescaleRangeMode = "Never"
        if value_range is None:
            display.RescaleTransferFunctionToDataRange(True, False)
        else:
            lut.RescaleTransferFunction(*value_range)
        if log:
            lut.MapControlPointsToLogSpace()
            lut.UseLogScale = 1
    display.SetScalarBarVisibility(view, True)
    legend(lut, view, title, discrete=bool(categories), at=at)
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


def most_linked_leaf(links, mesh):
    """The leaf element (a mesh.vtp element_id) that receives the most links
    itself: its fan of links to sources at several levels is the picture of
    Hanrahan et al. 1991."""
    import numpy as np
    rid = fetch_cells(links, "receiver_id")
    leaves = fetch_cells(mesh, "element_id") if mesh is not None else None
    if rid is None or len(rid) == 0:
        return None
    ids, counts = np.unique(rid, return_counts=True)
    if leaves is not None and np.isin(ids, leaves).any():
        keep = np.isin(ids, leaves)
        ids, counts = ids[keep], counts[keep]
    return int(ids[np.argmax(counts)])


def element_links(links, element):
    """The links received by `element` (receiver_id), with their count."""
    lum = luminance_of(links, "transport", "transport_luminance")
    t = Threshold(Input=lum, Scalars=["CELLS", "receiver_id"], LowerThreshold=element,
                  UpperThreshold=element, ThresholdMethod="Between")
    t.UpdatePipeline()
    return t, t.GetDataInformation().GetNumberOfCells()


def strongest_links(links, count):
    """The `count` links of largest transport luminance (0 = all): 151k
    lines of a Cornell box are a black hairball."""
    import numpy as np
    lum = luminance_of(links, "transport", "transport_luminance")
    v = fetch_cells(lum, "transport_luminance")
    if v is None or count <= 0 or len(v) <= count:
        return lum, f"all {0 if v is None else len(v)} links"
    cut = float(np.sort(v)[-count])
    return Threshold(Input=lum, Scalars=["CELLS", "transport_luminance"], LowerThreshold=cut,
                     UpperThreshold=float(v.max()), ThresholdMethod="Between"), \
        f"the {count} of {len(v)} links of largest transport"


def positive_range(source, array):
    """(smallest positive, largest) of cell array `array`, for a log scale."""
    import numpy as np
    source.UpdatePipeline()
    v = fetch_cells(source, array)
    v = v[v > 0] if v is not None else v
    if v is None or len(v) == 0:
        return (1e-6, 1.0)
    return (float(v.min()), float(max(v.max(), v.min() * 10)))


def context_mesh(mesh, view):
    """The scene as a light, half-transparent backdrop for lines."""
    md = Show(mesh, view)
    md.ColorArrayName = ["POINTS", ""]
    md.DiffuseColor = [0.85, 0.85, 0.85]
    md.Opacity = 0.35
    return md


DISCONTINUITY_ORDERS = [(0, "D0 (contact)"), (1, "D1"), (2, "D2")]
LUMINANCE_TITLE = "radiosity luminance (W/m^2)"
TRANSPORT_TITLE = "transport luminance B_s F (W/m^2)"


def main():
    a = parse()
    size = [int(x) for x in a.size.lower().split("x")]
    out = a.out or os.path.join(a.folder, "screenshots")
    os.makedirs(out, exist_ok=True)
    mesh_file = os.path.join(a.folder, "mesh.vtp")
    written = 0
    mesh = lum = None
    frame = None  # one camera for every view
    if os.path.exists(mesh_file):
        mesh = XMLPolyDataReader(FileName=[mesh_file])
        frame = mesh
        # hrad writes `luminance` (Rec. 709); older folders get it computed.
        lum = mesh if fetch_cells(mesh, "luminance") is not None else \
            luminance_of(mesh, "radiosity", "luminance")
        lum_range = (0.0, reflector_max(lum, "luminance"))
        v = new_view(size)
        d = Show(lum, v)
        unlit(d)
        color(d, v, "luminance", "CELLS", LUMINANCE_TITLE + ", lamp above range",
              value_range=lum_range)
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

    # The views saved as hrad.pvsm show what the screenshots show.
    state = new_view(size)
    if lum is not None:
        sd = Show(lum, state)
        unlit(sd)
        color(sd, state, "luminance", "CELLS", LUMINANCE_TITLE, value_range=lum_range)

    links_file = os.path.join(a.folder, "links.vtp")
    if os.path.exists(links_file):
        links = XMLPolyDataReader(FileName=[links_file])
        frame = frame or links
        element = a.element if a.element is not None else most_linked_leaf(links, mesh)
        shown = []
        if element is not None:
            sel, n = element_links(links, element)
            shown.append(("links.png", sel, f"{n} links received by element {element}", 2.5))
        sel, label = strongest_links(links, a.links)
        shown.append(("links_strongest.png", sel, label, 1.5))
        for name, sel, label, width in shown:
            v = new_view(size)
            if mesh is not None:
                context_mesh(mesh, v)
            d = Show(sel, v)
            color(d, v, "transport_luminance", "CELLS", f"{TRANSPORT_TITLE}\n{label}", log=True,
                  preset="Viridis (matplotlib)",
                  value_range=positive_range(sel, "transport_luminance"))
            d.LineWidth = width
            camera_from_front(v, frame)
            shot(v, os.path.join(out, name), size)
            Delete(v)
            written += 1
        sd = Show(shown[0][1], state)
        color(sd, state, "transport_luminance", "CELLS", TRANSPORT_TITLE, log=True,
              preset="Viridis (matplotlib)",
              value_range=positive_range(shown[0][1], "transport_luminance"),
              at=(0.02, 0.45, 0.43))
        sd.LineWidth = 2.5

    disc_file = os.path.join(a.folder, "discontinuities.vtp")
    if os.path.exists(disc_file):
        src = XMLPolyDataReader(FileName=[disc_file])
        frame = frame or src
        v = new_view(size)
        if mesh is not None:
            context_mesh(mesh, v)
        d = Show(src, v)
        color(d, v, "order", "CELLS", "discontinuity order", categories=DISCONTINUITY_ORDERS)
        d.LineWidth = 2.5
        camera_from_front(v, frame)
        shot(v, os.path.join(out, "discontinuities.png"), size)
        Delete(v)
        sd = Show(src, state)
        color(sd, state, "order", "CELLS", "discontinuity order", categories=DISCONTINUITY_ORDERS,
              at=(0.02, 0.08, 0.3))
        sd.LineWidth = 2.5
        written += 1

    vtm = os.path.join(a.folder, "compare.vtm")
    if os.path.exists(vtm):
        src = XMLMultiBlockDataReader(FileName=[vtm])
        # The method's mesh alone: both meshes cover the same surfaces and
        # would fight for the same pixels.
        from paraview.simple import ExtractBlock
        method = ExtractBlock(Input=src, Selectors=["/Root/method"])
        method.UpdatePipeline()
        if method.GetDataInformation().GetNumberOfCells() == 0:
            method = src
        diff = luminance_of(method, "difference", "difference_luminance")
        diff.UpdatePipeline()
        lo, hi = diff.CellData["difference_luminance"].GetRange()
        m = max(abs(lo), abs(hi), 1e-30)
        v = new_view(size)
        d = Show(diff, v)
        unlit(d)
        color(d, v, "difference_luminance", "CELLS",
              "luminance difference, method - reference (W/m^2)", preset="Cool to Warm",
              value_range=(-m, m))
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
