#!/usr/bin/env python3
"""Two thin plates stacked with a small gap, in a closed room: how well the
default method resolves the light between them, against path tracing.

The room is 3 x 3 x 2.5 m (z up) with a 1 x 1 m ceiling light over its
centre; two 1.2 x 1.2 m plates 4 cm thick float one above the other over the
room's centre, the lower one's top at z = 0.54 and the upper one's underside
GAP above it. No direct light reaches between them (the upper plate hides
the light from all of the lower plate's top but a strip at its edges): what
lights the gap is light from the room that enters at the edges and
interreflects between the plates, which falls off over a distance of the
order of the gap. Every material is one-sided and diffuse.

The script writes the scene as MGF, solves it with `hrad solve` (the
default hierarchical-dm, and `--method hierarchical`, with any extra solve
options given after `--`), takes the display vertices nearest to a line of
points across the middle of the lower top and the upper underside, path
traces those vertices with `hrad reference`, and prints each method's value
over the reference (1.00 = right; the reference's standard error is a few
per cent, printed too).

Usage (from the repository root; needs /usr/bin/python3 with vtk):
    /usr/bin/python3 experiments/scenes/stacked_plates.py [--gap 0.03]
        [--hrad build/bin/hrad] [--out /tmp/stacked-plates] [--paths 65536]
        [-- EXTRA SOLVE OPTIONS]
"""

import argparse
import csv
import os
import subprocess
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def box(x0, y0, z0, x1, y1, z1, inward=False):
    """The six faces of an axis-aligned box, normals out (in if `inward`)."""
    faces = [
        [(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)],
        [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],
        [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)],
        [(x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)],
        [(x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)],
        [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],
    ]
    return [f[::-1] for f in faces] if inward else faces


def scene(gap):
    out = ["# Two thin plates stacked over the centre of a closed room (stacked_plates.py)"]
    for name, rd, ed in [("wall", 0.7, None), ("floor", 0.5, None), ("wood", 0.6, None),
                         ("light", 0.0, 20000)]:
        out.append(f"m {name} =\n\trd {rd}" + (f"\n\ted {ed}" if ed else "") + "\n\tsides 1")
    count = [0]

    def face(pts):
        names = []
        for p in pts:
            count[0] += 1
            names.append(f"v{count[0]}")
            out.append(f"v v{count[0]} =\n\tp {p[0]:g} {p[1]:g} {p[2]:g}")
        out.append("f " + " ".join(names))

    room = box(0, 0, 0, 3, 3, 2.5, inward=True)
    out.append("o room\nm floor")
    face(room[0])
    out.append("m wall")
    for f in room[1:]:
        face(f)
    out.append("o\no light\nm light")
    face([(1, 1, 2.49), (1, 2, 2.49), (2, 2, 2.49), (2, 1, 2.49)])  # facing down
    out.append("o\no lower\nm wood")
    for f in box(0.9, 0.9, 0.5, 2.1, 2.1, 0.54):
        face(f)
    out.append("o\no upper\nm wood")
    for f in box(0.9, 0.9, 0.54 + gap, 2.1, 2.1, 0.58 + gap):
        face(f)
    out.append("o")
    return "\n".join(out) + "\n"


def vertices(vtp):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(vtp)
    r.Update()
    pd = r.GetOutput()
    return (vtk_to_numpy(pd.GetPoints().GetData()),
            vtk_to_numpy(pd.GetPointData().GetArray("radiosity"))[:, 0])


def nearest(P, B, p):
    """The vertex of P nearest to p in p's plane z = p.z, and its value."""
    d = np.linalg.norm(P - p, axis=1)
    d[np.abs(P[:, 2] - p[2]) > 1e-6] = np.inf
    i = int(np.argmin(d))
    return P[i], B[i]


def main():
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    argv = argv[:argv.index("--")] if "--" in argv else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--gap", type=float, default=0.03)
    ap.add_argument("--hrad", default="build/bin/hrad")
    ap.add_argument("--out", default="/tmp/stacked-plates")
    ap.add_argument("--paths", type=int, default=65536)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    mgf = os.path.join(a.out, "stacked_plates.mgf")
    with open(mgf, "w") as f:
        f.write(scene(a.gap))
    runs = {"hierarchical-dm": "dm_mesh.vtp", "hierarchical": "mesh.vtp"}
    for m in runs:
        subprocess.run([a.hrad, "solve", mgf, "--method", m, "--threads", str(a.threads), "-q",
                        "--render", "none", "-o", os.path.join(a.out, m)] + extra, check=True)
    # A line across the middle of the lower top (normal +z) and of the upper
    # underside (normal -z), snapped to the default method's display vertices.
    P, B = vertices(os.path.join(a.out, "hierarchical-dm", "dm_mesh.vtp"))
    rows = []
    for z, nz in [(0.54, 1), (0.54 + a.gap, -1)]:
        for x in np.linspace(0.95, 2.05, 12):
            v, _ = nearest(P, B, np.array([x, 1.5, z]))
            rows.append((v, nz))
    pts = os.path.join(a.out, "points.csv")
    with open(pts, "w") as f:
        f.write("x,y,z,nx,ny,nz\n")
        for v, nz in rows:
            f.write(f"{v[0]:.9g},{v[1]:.9g},{v[2]:.9g},0,0,{nz}\n")
    ref = os.path.join(a.out, "reference.csv")
    subprocess.run([a.hrad, "reference", mgf, "--points", pts, "--out", ref, "--min-paths",
                    str(a.paths), "--threads", str(a.threads), "-q"], check=True)
    refs = list(csv.DictReader(open(ref)))
    values = {}
    for m, vtp in runs.items():
        Pm, Bm = vertices(os.path.join(a.out, m, vtp)) if m == "hierarchical-dm" else (None, None)
        if m == "hierarchical-dm":
            values[m] = [nearest(Pm, Bm, v)[1] for v, _ in rows]
        else:  # leaf values, interpolated at the points by the leaf mesh's vertex values
            r = vtk.vtkXMLPolyDataReader()
            r.SetFileName(os.path.join(a.out, m, vtp))
            r.Update()
            pd = r.GetOutput()
            loc = vtk.vtkCellLocator()
            loc.SetDataSet(pd)
            loc.BuildLocator()
            arr = pd.GetPointData().GetArray("radiosity")
            got = []
            for v, _ in rows:
                cp, cid, sid, d2 = [0.0] * 3, vtk.reference(0), vtk.reference(0), vtk.reference(0.0)
                loc.FindClosestPoint(list(v), cp, cid, sid, d2)
                cell = pd.GetCell(cid)
                w = [0.0] * cell.GetNumberOfPoints()
                cell.EvaluatePosition(list(v), [0.0] * 3, vtk.reference(0), [0.0] * 3,
                                      vtk.reference(0.0), w)
                got.append(sum(arr.GetTuple3(cell.GetPointId(i))[0] * w[i]
                               for i in range(len(w))))
            values[m] = got
    print(f"gap {a.gap} m; value / path-traced reference at display vertices "
          f"(x along the line; lower top, then upper underside)")
    print("surface        x      ref     se/ref  " + "  ".join(f"{m:>15s}" for m in runs))
    for i, (v, nz) in enumerate(rows):
        b, se = float(refs[i]["B_r"]), float(refs[i]["se_r"])
        print(f"{'lower top' if nz > 0 else 'upper under':12s} {v[0]:6.3f} {b:8.4f} {se / b:8.3f}  "
              + "  ".join(f"{values[m][i] / b:15.2f}" for m in runs))


if __name__ == "__main__":
    main()
