"""What the sweep runner and the figure scripts share: running `hrad` and its
tools, cached path-traced references, flattening stats.json into CSV columns,
a CSV of results that grows one row at a time, and the generated test rooms.

Run the scripts with Debian's /usr/bin/python3 (matplotlib, numpy, vtk)."""

import csv
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def build_dir():
    """The build folder: $HRAD_BUILD, else build/ at the repository root."""
    return Path(os.environ.get("HRAD_BUILD", ROOT / "build"))


def tool(name):
    """Path of an executable of the build (hrad, hrad_convergence, ...)."""
    p = build_dir() / "bin" / name
    if not p.exists():
        sys.exit(f"{name} not found at {p}: build the project first or set HRAD_BUILD")
    return str(p)


def run(cmd, log=None):
    """Run a command; on failure raise RuntimeError with its stderr tail."""
    cmd = [str(c) for c in cmd]
    if log is not None:
        print("+ " + " ".join(cmd), file=log, flush=True)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        tail = "\n".join(r.stderr.strip().splitlines()[-5:])
        raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}): {tail}")
    return r.stdout


def option_args(options):
    """{'bounds-epsilon': 1e-4, 'no-ambient': True} -> ['--bounds-epsilon', '0.0001', '--no-ambient']."""
    args = []
    for k, v in options.items():
        if isinstance(v, bool):
            if v:
                args.append("--" + k)
        else:
            args += ["--" + k, str(v)]
    return args


def solve(scene, method, out, options=None, reference=None, threads=None):
    """`hrad solve` into folder `out`; returns the parsed stats.json."""
    cmd = [tool("hrad"), "solve", scene, "--method", method, "--out", out, "-q"]
    cmd += option_args(options or {})
    if reference:
        cmd += ["--reference", reference]
    if threads:
        cmd += ["--threads", threads]
    run(cmd)
    with open(Path(out) / "stats.json") as f:
        return json.load(f)


def reference(scene, cache_dir, per_patch=8, min_paths=1024, target_error=0.0, seed=1,
              max_paths=65536):
    """A path-traced reference at `per_patch` stratified points on every patch,
    cached in `cache_dir` under a name made of the scene and the settings, so
    that every run and figure with the same settings shares one."""
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    # Keyed by the scene's content, not its name, so that an edited scene file
    # gets a new reference.
    key = json.dumps([scene_digest(scene), per_patch, min_paths, target_error, seed,
                      max_paths])
    stem = Path(str(scene)).stem or "scene"
    name = f"{stem}-ref-{hashlib.sha1(key.encode()).hexdigest()[:10]}.csv"
    path = cache_dir / name
    if path.exists():
        return str(path)
    with tempfile.TemporaryDirectory(dir=cache_dir) as tmp:
        pts = Path(tmp) / "points.csv"
        run([tool("hrad"), "sample-points", scene, "--per-patch", per_patch, "--seed", seed,
             "--out", pts])
        part = Path(tmp) / name
        run([tool("hrad"), "reference", scene, "--points", pts, "--out", part, "--min-paths",
             min_paths, "--max-paths", max_paths, "--target-error", target_error, "--seed",
             seed, "-q"])
        os.replace(part, path)
    return str(path)


def flatten(stats, skip=("options", "command", "per_pass", "output")):
    """Every numeric leaf of stats.json as {'a.b.c': value}; lists and strings
    are left out, so keys added by other metrics become columns by themselves."""
    out = {}

    def walk(prefix, v):
        if isinstance(v, dict):
            for k, x in v.items():
                if not prefix and k in skip:
                    continue
                walk(prefix + [k], x)
        elif isinstance(v, bool):
            out[".".join(prefix)] = int(v)
        elif isinstance(v, (int, float)):
            out[".".join(prefix)] = v

    walk([], stats)
    return out


def summary_columns(stats):
    """The columns every row has, whatever the method: elements, links, rays,
    time by phase, peak memory."""
    # Links: those of the hierarchy, or the nonzero form factors of a uniform
    # matrix (every element pair that interacts), the n^2 of Hanrahan et al. 1991.
    links = stats.get("links", {})
    if isinstance(links, dict):
        links = links.get("total", stats.get("form_factor_nonzeros", ""))
    row = {
        "elements": stats.get("elements", ""),
        "links": links if links is not None else "",
        "rays": stats.get("rays_total", ""),
        "peak_memory_bytes": stats.get("peak_memory_bytes", ""),
    }
    for phase, t in stats.get("phases", {}).items():
        row["time_" + phase] = t
    return row


class ResultsCsv:
    """A CSV of runs keyed by `run_id`. Each add() rewrites the file
    atomically (temporary name, then rename), widening the header when a row
    brings new columns, so an interrupted sweep leaves a complete file and
    resumes where it stopped."""

    def __init__(self, path, first_columns=()):
        self.path = Path(path)
        self.rows = []
        self.header = list(first_columns)
        if self.path.exists():
            with open(self.path, newline="") as f:
                reader = csv.DictReader(f)
                for c in reader.fieldnames or []:
                    if c not in self.header:
                        self.header.append(c)
                self.rows = list(reader)
        self.ids = {r["run_id"] for r in self.rows}

    def __contains__(self, run_id):
        return run_id in self.ids

    def add(self, row):
        for k in row:
            if k not in self.header:
                self.header.append(k)
        self.rows.append({k: row.get(k, "") for k in self.header})
        self.ids.add(row["run_id"])
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=self.header, extrasaction="ignore")
            w.writeheader()
            for r in self.rows:
                w.writerow({k: r.get(k, "") for k in self.header})
        os.replace(tmp, self.path)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(s):
    """A CSV cell as float; NaN when empty or not a number."""
    try:
        return float(s)
    except (TypeError, ValueError):
        return math.nan


def write_csv(path, rows, header=None):
    header = header or list(dict.fromkeys(k for r in rows for k in r))
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in header})


# ---------------------------------------------------------------------------
# Generated scenes

def _quad(o, u, v):
    return [o, [o[i] + u[i] for i in range(3)], [o[i] + u[i] + v[i] for i in range(3)],
            [o[i] + v[i] for i in range(3)]]


def room_with_boxes(k, path):
    """Write an OBJ (and its MTL) of a room 8 x 3 x 8 with a 4 x 4 light in a
    hole of the ceiling and k boxes (0.4 on a side, open at the bottom) on an
    8 x 8 grid of places in bit-reversed order, so that any k is spread
    evenly: the scene of the link-scaling test (tests/hierarchy). 10 + 5k
    patches, k <= 64. Returns the OBJ path."""
    assert 0 <= k <= 64
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    w, h = 8.0, 3.0
    quads = [
        (_quad([0, 0, 0], [0, 0, w], [w, 0, 0]), "white"),
        (_quad([0, 0, 0], [w, 0, 0], [0, h, 0]), "white"),
        (_quad([0, 0, w], [0, h, 0], [w, 0, 0]), "white"),
        (_quad([0, 0, 0], [0, h, 0], [0, 0, w]), "white"),
        (_quad([w, 0, 0], [0, 0, w], [0, h, 0]), "white"),
    ]
    l0, l1 = 2.0, 6.0
    quads += [
        (_quad([0, h, 0], [w, 0, 0], [0, 0, l0]), "white"),
        (_quad([0, h, l1], [w, 0, 0], [0, 0, w - l1]), "white"),
        (_quad([0, h, l0], [l0, 0, 0], [0, 0, l1 - l0]), "white"),
        (_quad([l1, h, l0], [w - l1, 0, 0], [0, 0, l1 - l0]), "white"),
        (_quad([l0, h, l0], [l1 - l0, 0, 0], [0, 0, l1 - l0]), "light"),
    ]

    def reverse6(i):
        return sum(((i >> b) & 1) << (5 - b) for b in range(6))

    a = 0.4
    for i in range(k):
        cell = reverse6(i)
        x0, z0 = 0.8 + (cell % 8) * 0.9, 0.8 + (cell // 8) * 0.9
        x1, z1 = x0 + a, z0 + a
        quads += [
            (_quad([x0, a, z0], [0, 0, a], [a, 0, 0]), "box"),
            (_quad([x0, 0, z0], [0, a, 0], [a, 0, 0]), "box"),
            (_quad([x0, 0, z1], [a, 0, 0], [0, a, 0]), "box"),
            (_quad([x0, 0, z0], [0, 0, a], [0, a, 0]), "box"),
            (_quad([x1, 0, z0], [0, a, 0], [0, 0, a]), "box"),
        ]
    mtl = path.with_suffix(".mtl")
    mtl.write_text(
        "newmtl white\nKd 0.7 0.7 0.7\nKe 0 0 0\n"
        "newmtl light\nKd 0 0 0\nKe 2 2 2\n"
        "newmtl box\nKd 0.5 0.6 0.7\nKe 0 0 0\n")
    lines = [f"# room with {k} boxes (experiments/hradlib.py)", f"mtllib {mtl.name}"]
    vi = 1
    for q, m in quads:
        lines.append(f"usemtl {m}")
        for p in q:
            lines.append("v {:.6f} {:.6f} {:.6f}".format(*p))
        lines.append(f"f {vi} {vi + 1} {vi + 2} {vi + 3}")
        vi += 4
    path.write_text("\n".join(lines) + "\n")
    return str(path)


MAX_ROOM_BOXES = 64  # the places of room_with_boxes' grid


def check_scene_name(name):
    """A ValueError naming what is wrong with a scene argument `room:K`."""
    if name.startswith("room:"):
        k = name.split(":", 1)[1]
        if not k.isdigit() or not 0 <= int(k) <= MAX_ROOM_BOXES:
            raise ValueError(f"scene '{name}': room:K needs an integer K from 0 to "
                             f"{MAX_ROOM_BOXES} (the boxes' places)")


def resolve_scene(name, work_dir):
    """A scene argument of a sweep or figure: a built-in name, a file, or
    `room:K` (a generated room with K boxes, written into work_dir)."""
    if name.startswith("room:"):
        check_scene_name(name)
        k = int(name.split(":", 1)[1])
        return room_with_boxes(k, Path(work_dir) / "scenes" / f"room{k}.obj")
    return name


def scene_digest(scene):
    """SHA-256 of the scene's geometry and materials, as hrad's reference
    cache keys it (`hrad info --json`): the same for a renamed copy, new when
    the file changes."""
    info = json.loads(run([tool("hrad"), "info", scene, "--json"]))
    return info["digest"]


def clean_dir(path):
    path = Path(path)
    if path.exists():
        shutil.rmtree(path)
    return path


# ---------------------------------------------------------------------------
# Reading the VTK output (python3-vtk9)

def read_polydata(path):
    """mesh.vtp or links.vtp as numpy arrays: `points` (n x 3), `cells` (a
    list of vertex-index arrays, polygons or lines), `cell` and `point` data
    by name (n or n x 3)."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    r = vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    d = r.GetOutput()
    if d.GetNumberOfPoints() == 0 and not Path(path).exists():
        raise FileNotFoundError(path)
    pts = vtk_to_numpy(d.GetPoints().GetData()).astype(float) if d.GetPoints() else np.zeros((0, 3))
    cells = []
    for arr in (d.GetPolys(), d.GetLines()):
        conn = vtk_to_numpy(arr.GetConnectivityArray()) if arr.GetNumberOfCells() else []
        offs = vtk_to_numpy(arr.GetOffsetsArray()) if arr.GetNumberOfCells() else []
        for i in range(len(offs) - 1):
            cells.append(conn[offs[i]:offs[i + 1]])
    data = {}
    for kind, fd in (("cell", d.GetCellData()), ("point", d.GetPointData())):
        # Numeric arrays only (GetArray is None for the string array "object").
        data[kind] = {fd.GetArrayName(i): vtk_to_numpy(fd.GetArray(i))
                      for i in range(fd.GetNumberOfArrays()) if fd.GetArray(i) is not None}
    return {"points": pts, "cells": cells, "cell": data["cell"], "point": data["point"]}


def luminance(rgb):
    """Rec. 709 luminance of linear RGB rows (the project's luminance)."""
    import numpy as np
    rgb = np.asarray(rgb, dtype=float)
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]


_NORMS = {"l1": "relative L1 error", "l2": "relative L2 error", "max": "relative max. error",
          "rmse": "RMSE", "relative_rmse": "relative RMSE"}
_SETS = {"cell": "element values", "vertex": "vertex values",
         "cell_non_emitting": "element values, non-emitting surfaces",
         "vertex_non_emitting": "vertex values, non-emitting surfaces",
         "cell_near_boundaries": "element values near shadow boundaries",
         "vertex_near_boundaries": "vertex values near shadow boundaries"}


def metric_label(key):
    """Words for a flattened stats.json metric key, for an axis label:
    reference_error.vertex_non_emitting.luminance.l2 ->
    "relative L2 error of luminance (vertex values, non-emitting surfaces)"."""
    parts = key.split(".")
    if len(parts) == 4 and parts[0] == "reference_error" and parts[3] in _NORMS:
        what = {"luminance": "luminance", "rgb": "RGB"}.get(parts[2], parts[2])
        return f"{_NORMS[parts[3]]} of {what} ({_SETS.get(parts[1], parts[1])})"
    if parts[0] == "image_error" and parts[-1] in _NORMS:
        return f"{_NORMS[parts[-1]]} of the image"
    return key.replace("_", " ")
