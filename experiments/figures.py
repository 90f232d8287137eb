#!/usr/bin/python3
"""The classic figures of hierarchical radiosity, each one command, each
writing PNG and the CSV behind it into the output folder:

    experiments/figures.py 3 --out figures/          # one figure
    experiments/figures.py all --out figures/        # 1-12, 14, 15
    experiments/figures.py quick --quick --out f/    # the CI set
    experiments/figures.py references --out figures/ # only the references 3, 5, 6 share

 1 link structure of a hierarchical solution (Hanrahan et al. 1991)
 2 links against patches at fixed epsilon, against n^2 for the uniform mesh
 3 progressive shooting after 1, 10, 50, 200 shots, with and without ambient
 4 convergence of Jacobi, Gauss-Seidel and Southwell against iterations and time
 5 meshes side by side: uniform, hierarchical, hierarchical-dm, with images
 6 discontinuity meshing against regular subdivision at equal element count
 7 hemicube form-factor error against resolution (against Lambert's formula)
 8 error against cost for all methods, Cornell box and a larger room
 9 error bounds: width of [B_lo, B_hi] against the true error per element
10 error against time on the furnished room for every method, from the sweep
   experiments/sweeps/furnished_room.toml (not in the quick set: it solves a
   220-polygon room with every method)
11 radiosity textures (bicubic) against vertex colours at equal rendering cost
   (textures of a fine solution against vertex colours of coarser ones)
12 clustering's cost: time and links against input polygons, log-log, with
   and without clustering, on generated rooms and offices from 10^3 to 10^5
   polygons (not in the quick set: the sweep experiments/sweeps/scaling.toml
   takes about half an hour on 2 cores)
14 error against cost for each basis, after Zatz 1993 (not in the quick set)
15 one Galerkin solution shown as vertex colours, higher-order cells and
   bicubic textures at equal rendering cost, each image and its error map
   against a path-traced image of the same pixels, and error against cost
   for each mode

--quick uses small meshes, few reference points and short paths (the CI
set); without it the settings are those of the published-style figures.
Intermediate runs go to OUT/work/ and are reused when present (delete the
folder to recompute). Figures 5 and 6 need `--method hierarchical-dm`.
"""

import argparse
import json
import math
import resource
import shutil
import sys
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import hradlib  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import plotstyle  # noqa: E402
from plotstyle import bare, discrete_colorbar, log_ticks  # noqa: E402

plotstyle.apply()

SCENES = Path(__file__).resolve().parent / "scenes"
ERROR = "reference_error.vertex_non_emitting.luminance.l2"


class Figure:
    """Context of one figure: its settings, work folder and written files."""

    def __init__(self, number, out, quick, args):
        self.number = number
        self.out = Path(out)
        self.quick = quick
        self.args = args
        self.work = self.out / "work" / f"fig{number}"
        self.work.mkdir(parents=True, exist_ok=True)
        self.files = []

    def q(self, quick, full):
        return quick if self.quick else full

    def path(self, name):
        p = self.out / f"fig{self.number}_{name}"
        self.files.append(p)
        return p

    def save(self, fig, name):
        """NAME.png at 300 dpi and NAME.pdf (vector, fonts embedded) beside it."""
        p = self.path(name)
        fig.savefig(p, dpi=300)
        fig.savefig(self.path(Path(name).with_suffix(".pdf").name))
        plt.close(fig)

    def csv(self, name, rows, header=None):
        hradlib.write_csv(self.path(name), rows, header)

    def reference(self, scene):
        return hradlib.reference(scene, self.out / "work" / "references",
                                 per_patch=self.q(4, 16), min_paths=self.q(512, 4096),
                                 target_error=self.q(0.0, 0.003))

    def solve(self, scene, method, name, options, reference=None):
        """`hrad solve` into work/NAME, reused when its stats.json exists.
        The run's CPU time (user + sys of the process and its threads, the
        measure that load on a shared machine does not inflate) is kept in
        work/NAME/cpu_seconds.txt and returned as stats["cpu_seconds"]."""
        folder = self.work / name
        stats = folder / "stats.json"
        cpu = folder / "cpu_seconds.txt"
        if not stats.exists():
            t0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            hradlib.solve(scene, method, folder, options, reference=reference,
                          threads=self.args.threads)
            t1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu.write_text(f"{t1.ru_utime - t0.ru_utime + t1.ru_stime - t0.ru_stime:.6f}\n")
        with open(stats) as f:
            s = json.load(f)
        s["cpu_seconds"] = float(cpu.read_text()) if cpu.exists() else math.nan
        return s, folder


def polygon_normal(p):
    """Unit normal of a planar polygon by Newell's method (robust where
    consecutive corners are collinear, as at T-vertices)."""
    n = np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)
    return n / max(np.linalg.norm(n), 1e-300)


def mesh_patches_facing(mesh, normal, lowest=True):
    """Cell indices of mesh polygons whose normal is `normal` and that lie in
    the lowest (or highest) such plane: the floor of a room."""
    pts = mesh["points"]
    keep, heights = [], []
    normal = np.asarray(normal, dtype=float)
    for i, c in enumerate(mesh["cells"]):
        p = pts[c]
        if np.dot(polygon_normal(p), normal) < 0.999:
            continue
        keep.append(i)
        heights.append(float(np.dot(p[0], normal)))
    if not keep:
        return []
    h = min(heights) if lowest else max(heights)
    scale = max(np.ptp(pts, axis=0).max(), 1e-12)
    return [i for i, y in zip(keep, heights) if abs(y - h) < 1e-6 * scale]


def draw_floor(ax, mesh, title):
    """The floor's elements seen from above as a line drawing, black edges on
    white, as Lischinski et al. 1993 show their meshes: how a method
    subdivided the floor (the shading is in the images beside it)."""
    from matplotlib.collections import PolyCollection
    cells = mesh_patches_facing(mesh, [0, 1, 0])
    polys = [mesh["points"][mesh["cells"][i]][:, [0, 2]] for i in cells]
    pc = PolyCollection(polys, facecolors="white", edgecolors="black",
                        linewidths=max(0.08, min(0.4, 40.0 / math.sqrt(max(len(polys), 1)))))
    ax.add_collection(pc)
    ax.autoscale()
    ax.invert_xaxis()  # as seen from above with the camera's left and right (camera along +z)
    ax.set_aspect("equal")
    ax.set_title(title)
    bare(ax)
    return len(cells)


def show_image(ax, png, title=None):
    ax.imshow(plt.imread(png))
    bare(ax)
    if title:
        ax.set_title(title)


def error_of(stats, key=ERROR):
    return hradlib.flatten(stats).get(key, math.nan)


# ---------------------------------------------------------------------------

def fig1(f):
    """Links between element centres over the mesh of a small scene: floor,
    back wall and a light, solved hierarchically with the BF oracle."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection
    scene = str(SCENES / "two_walls.obj")
    eps = f.q(3e-3, 1e-3)
    stats, folder = f.solve(scene, "hierarchical", "bf", {"oracle": "bf", "bf-epsilon": eps,
                                                         "render": "none"})
    mesh = hradlib.read_polydata(folder / "mesh.vtp")
    links = hradlib.read_polydata(folder / "links.vtp")
    # matplotlib's z axis is up; the scene's up is y.
    for d in (mesh, links):
        d["points"] = d["points"][:, [0, 2, 1]]
    seg = np.array([links["points"][c] for c in links["cells"]])
    lvl = links["cell"]["receiver_level"] + links["cell"]["source_level"]
    rows = [{"receiver_x": s[0][0], "receiver_y": s[0][2], "receiver_z": s[0][1],
             "source_x": s[1][0], "source_y": s[1][2], "source_z": s[1][1],
             "form_factor": ff, "receiver_level": rl, "source_level": sl}
            for s, ff, rl, sl in zip(seg, links["cell"]["form_factor"],
                                     links["cell"]["receiver_level"], links["cell"]["source_level"])]
    f.csv("links.csv", rows)
    # As Hanrahan et al. 1991 draw them: the element quadtrees as a line
    # drawing and every link as a line between the centres of its two
    # elements, here coloured by how deep in the trees it sits.
    fig = plt.figure(figsize=(6, 5.2))
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    polys = [mesh["points"][c] for c in mesh["cells"]]
    ax.add_collection3d(Poly3DCollection(polys, facecolors=(0.96, 0.96, 0.96, 1.0),
                                         edgecolors="black", linewidths=0.4))

    def lines(cmap, norm):
        lc = Line3DCollection(seg, array=lvl, cmap=cmap, norm=norm, linewidths=0.45)
        ax.add_collection3d(lc)
        return lc

    discrete_colorbar(fig, lines, lvl, "receiver level + source level", cmap="tab10",
                      ax=ax, shrink=0.55, pad=0.02)
    ax.set_xlim(0, 1), ax.set_ylim(0, 1), ax.set_zlim(0, 1)
    ax.set_box_aspect((1, 1, 1))
    ax.set_axis_off()
    ax.view_init(elev=22, azim=-58)
    ax.set_title(f"{len(seg)} links between {len(polys)} elements "
                 f"(BF oracle, $\\varepsilon$ = {eps:g})")
    f.save(fig, "links.png")


def fig2(f):
    """Links against patches at fixed epsilon, rooms with k boxes."""
    ks = f.q([1, 4, 16], [1, 2, 4, 8, 16, 32, 64])
    ks_uniform = f.q([1, 4, 16], [1, 2, 4, 8, 16, 32])
    eps = f.q(1e-3, 4e-4)
    per_patch = f.q(4, 16)
    rows = []
    for k in ks:
        scene = hradlib.room_with_boxes(k, f.work / "scenes" / f"room{k}.obj")
        s, _ = f.solve(scene, "hierarchical", f"h{k}", {"bounds-epsilon": eps, "render": "none"})
        rows.append({"method": "hierarchical", "boxes": k, "patches": s["scene"]["patches"],
                     "elements": s["elements"], "links": s["links"]["total"],
                     "initial_links": s["links"]["initial"], "seconds": s["phases"]["total"]})
        if k in ks_uniform:
            s, _ = f.solve(scene, "uniform", f"u{k}", {"elements-per-patch": per_patch,
                                                       "shadow-rays": 4, "render": "none"})
            rows.append({"method": "uniform", "boxes": k, "patches": s["scene"]["patches"],
                         "elements": s["elements"], "links": s["form_factor_nonzeros"],
                         "initial_links": "", "seconds": s["phases"]["total"]})
    f.csv("links.csv", rows)
    fig, ax = plt.subplots(figsize=(5, 3.8))
    for method, style in (("hierarchical", "o-"), ("uniform", "s-")):
        r = [x for x in rows if x["method"] == method]
        p = np.array([x["patches"] for x in r], float)
        n = np.array([x["links"] for x in r], float)
        slope = np.polyfit(np.log(p), np.log(n), 1)[0] if len(r) > 1 else math.nan
        label = (f"{method} ($\\varepsilon$ = {eps:g})" if method == "hierarchical"
                 else f"uniform ({per_patch} elements per patch)")
        ax.loglog(p, n, style, label=f"{label}: slope {slope:.2f}")
    p = np.array(sorted({x["patches"] for x in rows}), float)
    ax.loglog(p, p ** 2 * (per_patch ** 2) / 2, "k:", label="$n^2/2$ ($n$ elements, uniform)")
    ax.set_xlabel("patches in the scene")
    ax.set_ylabel("links (uniform: non-zero form factors)")
    ax.grid(True, which="major")
    log_ticks(ax)
    ax.legend()
    ax.set_title("Links against scene size (rooms with k boxes)")
    fig.tight_layout()
    f.save(fig, "links_vs_patches.png")


def fig3(f):
    """Progressive refinement after 1, 10, 50, 200 shots, with and without the
    ambient term (Cohen et al. 1988)."""
    shots = [1, 10, 50, 200]
    ref = f.reference("cornell")
    per_patch, res = f.q(16, 64), f.q(96, 320)
    # One exposure for all eight images, so that they show how the light
    # grows: the 99th percentile of the reference radiance of the reflecting
    # patches maps to 0.9 (hrad's automatic exposure does so for one image).
    _, patches = f.solve("cornell", "progressive", "patches",
                         {"elements-per-patch": 1, "max-shots": 1, "render": "none"})
    pm = hradlib.read_polydata(patches / "mesh.vtp")["cell"]
    emitting = {int(p) for p, e in zip(pm["patch_id"], pm["emission"]) if max(e) > 0}
    radiance = np.array([hradlib.luminance([float(r["B_r"]), float(r["B_g"]), float(r["B_b"])])
                         for r in hradlib.read_csv(ref)
                         if int(r["patch_id"]) not in emitting]) / math.pi
    exposure = 0.9 / np.percentile(radiance, 99)
    rows = []
    fig, axes = plt.subplots(2, 4, figsize=(10, 5.6))
    for i, ambient in enumerate((True, False)):
        for j, k in enumerate(shots):
            opts = {"elements-per-patch": per_patch, "max-shots": k, "tolerance": 1e-12,
                    "resolution": res, "spp": 1, "no-ambient": not ambient,
                    "exposure": f"{exposure:.6g}"}
            name = f"{'amb' if ambient else 'noamb'}{k}"
            s, folder = f.solve("cornell", "progressive", name, opts, reference=ref)
            unshot = hradlib.flatten(s).get("unshot_fraction", math.nan)
            rows.append({"shots": k, "ambient": int(ambient), "elements": s["elements"],
                         "unshot_fraction": unshot, "error_l2": error_of(s),
                         "image": str(folder / "image.png")})
            # A sequence as Cohen et al. 1988 show it: one row per variant,
            # the shot count above each column, the error below each image.
            ax = axes[i, j]
            show_image(ax, folder / "image.png", f"{k} shot{'s' if k > 1 else ''}" if i == 0
                       else None)
            ax.set_xlabel(f"L2 error {error_of(s):.3f}, unshot power {100 * unshot:.0f}%")
            if j == 0:
                ax.set_ylabel("with ambient term" if ambient else "without ambient term")
    fig.suptitle("Progressive refinement (Cohen et al. 1988), "
                 f"{rows[0]['elements']} elements")
    fig.tight_layout()
    f.save(fig, "progressive.png")
    f.csv("progressive.csv", rows)


def fig4(f):
    """Error and residual against iterations and time for the iterative
    solvers, against the direct solution of the same system."""
    data = f.path("convergence.csv")
    hradlib.run([hradlib.tool("hrad_convergence"), "cornell", "--out", data,
                 "--elements-per-patch", f.q(4, 64), "--max-iterations", f.q(30, 80),
                 "--shadow-rays", f.q(4, 16)])
    rows = hradlib.read_csv(data)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for solver in ("jacobi", "gauss-seidel", "southwell"):
        r = [x for x in rows if x["solver"] == solver]
        it = np.array([float(x["iterations"]) for x in r])
        err = np.array([float(x["l2"]) for x in r])
        res = np.array([float(x["residual"]) for x in r])
        sec = np.array([float(x["seconds"]) for x in r])
        line, = axes[0].semilogy(it, err, "o-", label=f"{solver}: error")
        axes[0].semilogy(it, res, "--", color=line.get_color(), label=f"{solver}: residual")
        axes[1].loglog(np.maximum(sec, 1e-6), err, "o-", label=solver)
    axes[0].set_xlabel("iterations (Southwell: relaxations / n)")
    axes[0].set_ylabel("relative L2 error (luminance) / relative residual")
    axes[1].set_xlabel("solve time (s)")
    axes[1].set_ylabel("relative L2 error (luminance)")
    for ax in axes:
        ax.grid(True, which="major")
        log_ticks(ax)
        ax.legend()
    fig.suptitle(f"Convergence on the Cornell box, {rows[0]['elements']} elements, "
                 "against the direct solution")
    fig.tight_layout()
    f.save(fig, "convergence.png")


def fig5(f):
    """Uniform, hierarchical (regular subdivision: --no-contact-split) and
    hierarchical with discontinuity meshing (irregular), the floor meshes and
    the images."""
    dm = f.args.dm_method
    ref = f.reference("cornell")
    res = f.q(128, 400)
    # hierarchical without its default split along the contact lines: the
    # regular subdivision of the figure's title.
    runs = [("uniform", "uniform", {"elements-per-patch": f.q(64, 256)}),
            ("hierarchical", "hierarchical", {"bounds-epsilon": f.q(2e-4, 5e-5),
                                              "no-contact-split": True}),
            (dm, "dm", {"bounds-epsilon": f.q(2e-4, 5e-5)})]
    fig, axes = plt.subplots(2, 3, figsize=(12, 8.4))
    rows = []
    for j, (method, name, opts) in enumerate(runs):
        opts = dict(opts, resolution=res)
        s, folder = f.solve("cornell", method, name, opts, reference=ref)
        mesh = hradlib.read_polydata(folder / "mesh.vtp")
        n = draw_floor(axes[0, j], mesh, f"{method}: {s['elements']} elements\n"
                       f"L2 error {error_of(s):.3f}")
        show_image(axes[1, j], folder / "image.png")
        rows.append({"method": method, "elements": s["elements"], "floor_elements": n,
                     "links": hradlib.summary_columns(s)["links"], "error_l2": error_of(s),
                     "seconds": s["phases"]["total"]})
    fig.suptitle("Uniform, regular (hierarchical) and irregular (discontinuity) subdivision")
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    f.save(fig, "meshes.png")
    f.csv("meshes.csv", rows)


def fig6(f):
    """Discontinuity meshing against regular hierarchical subdivision
    (hierarchical with --no-contact-split) at equal element count, near the
    shadows on the Cornell box floor (Lischinski et al. 1993). Error against elements for both, and the two floor meshes whose
    element counts are closest."""
    dm = f.args.dm_method
    ref = f.reference("cornell")
    # The quick set's coarse point is coarse enough for its error to stand out
    # of the quick reference's noise (about 1.8%): at 1e-3 and 3e-4 the
    # default method's error is below it, and the two are indistinguishable.
    eps_list = f.q([1e-2, 3e-4], [1e-3, 3e-4, 1e-4, 3e-5])
    rows = []
    for method, name in (("hierarchical", "h"), (dm, "dm")):
        for eps in eps_list:
            # Regular subdivision: hierarchical without its default split
            # along the contact lines (a D0 discontinuity mesh of its own).
            opts = {"bounds-epsilon": eps, "render": "none"}
            if method == "hierarchical":
                opts["no-contact-split"] = True
            s, folder = f.solve("cornell", method, f"{name}{eps:g}", opts, reference=ref)
            flat = hradlib.flatten(s)
            shadow = {k: v for k, v in flat.items()
                      if k.startswith("reference_error.vertex_near_boundaries")
                      and k.endswith("luminance.l2")}
            row = {"method": method, "bounds_epsilon": eps, "elements": s["elements"],
                   "error_l2": error_of(s), "folder": str(folder)}
            row.update(shadow)
            rows.append(row)
    f.csv("dm_vs_regular.csv", rows)
    shadow_keys = sorted({k for r in rows for k in r if "near_boundaries" in k})
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for method in (dm, "hierarchical"):
        r = sorted((x for x in rows if x["method"] == method), key=lambda x: x["elements"])
        axes[0].loglog([x["elements"] for x in r], [x["error_l2"] for x in r], "o-",
                       label=f"{method}: all points")
        for k in shadow_keys[:1]:
            axes[0].loglog([x["elements"] for x in r], [x.get(k, math.nan) for x in r], "s--",
                           label=f"{method}: near shadow boundaries")
    axes[0].set_xlabel("elements")
    axes[0].set_ylabel("relative L2 error (luminance, vertex values)")
    axes[0].grid(True, which="major")
    log_ticks(axes[0])
    axes[0].legend()
    # The pair of runs with the closest element counts.
    pairs = [(abs(math.log(a["elements"] / b["elements"])), a, b)
             for a in rows if a["method"] == "hierarchical"
             for b in rows if b["method"] == dm]
    _, a, b = min(pairs, key=lambda t: t[0])
    for ax, r in zip(axes[1:], (a, b)):
        draw_floor(ax, hradlib.read_polydata(Path(r["folder"]) / "mesh.vtp"),
                   f"{r['method']}: {r['elements']} elements, "
                   f"$\\varepsilon$ = {r['bounds_epsilon']:g}")
    fig.suptitle("Discontinuity meshing against regular subdivision")
    fig.tight_layout()
    f.save(fig, "dm_vs_regular.png")


def fig7(f):
    """Hemicube form-factor error against resolution."""
    data = f.path("hemicube_error.csv")
    res = f.q([4, 8, 16, 32, 64, 128], [4, 8, 16, 32, 64, 128, 256, 512, 1024])
    hradlib.run([hradlib.tool("hrad_hemicube_error"), "--out", data, "--resolutions"] + res)
    rows = hradlib.read_csv(data)
    fig, ax = plt.subplots(figsize=(5, 3.8))
    for pl in dict.fromkeys(r["placement"] for r in rows):
        r = [x for x in rows if x["placement"] == pl]
        ax.loglog([float(x["resolution"]) for x in r],
                  [max(float(x["relative_error"]), 1e-12) for x in r], "o-", label=pl)
    x = np.array([float(v) for v in res])
    ax.loglog(x, 1.0 / x, "k:", label="1 / resolution")
    ax.set_xlabel("hemicube resolution (pixels along the top face)")
    ax.set_ylabel("relative error of the form factor (point to square)")
    ax.grid(True, which="major")
    log_ticks(ax)
    ax.legend()
    ax.set_title("Hemicube (Cohen and Greenberg 1985) against Lambert's formula")
    fig.tight_layout()
    f.save(fig, "hemicube_error.png")


def fig8(f):
    """Error against time, links and elements for all methods (a sweep)."""
    import sweep
    sweep_file = Path(__file__).resolve().parent / "sweeps" / f.q("quick.toml", "cornell.toml")
    spec = sweep.load_sweep(sweep_file)
    data = f.out / "fig8_error_vs_cost.csv"
    if f.args.sweep_csv and not data.exists():
        # The runs of a completed sweep of the same file are not repeated:
        # run_sweep skips every run already in the CSV.
        shutil.copyfile(f.args.sweep_csv, data)
    sweep.run_sweep(spec, data, threads=f.args.threads, work=f.work)
    f.files.append(data)
    for p in sweep.plot(data, f.work / "plots", spec.get("metric", ERROR)):
        target = f.out / f"fig8_{p.name}"
        p.replace(target)
        f.files.append(target)


def fig9(f):
    """Error bounds against the true error per element: the bounds solve of
    the hierarchy (Lischinski, Smits and Greenberg 1994), judged by path-traced
    radiosity averaged over points inside each element."""
    s, folder = f.solve("cornell", "hierarchical", "bounds",
                        {"oracle": "bounds", "bounds-epsilon": f.q(1e-3, 1e-4),
                         "render": "none"})
    mesh = hradlib.read_polydata(folder / "mesh.vtp")
    cd = mesh["cell"]
    if "radiosity_lower" not in cd:
        raise RuntimeError("mesh.vtp has no radiosity_lower/upper: no bounds were solved")
    rng = np.random.default_rng(1)
    candidates = [i for i in range(len(mesh["cells"]))
                  if hradlib.luminance(cd["emission"][i]) == 0]
    chosen = sorted(rng.choice(candidates, size=min(len(candidates), f.q(120, 800)),
                               replace=False))
    # Four points per element, halfway from the centroid to each corner (or
    # the centroid and corner midpoints for triangles): their mean approximates
    # the element's mean radiosity to second order.
    pts_rows = []
    for e in chosen:
        p = mesh["points"][mesh["cells"][e]]
        c = p.mean(axis=0)
        n = polygon_normal(p)
        inner = [(c + v) / 2 for v in p] if len(p) >= 4 else [c] + [(c + v) / 2 for v in p]
        for x in inner:
            pts_rows.append({"x": x[0], "y": x[1], "z": x[2], "nx": n[0], "ny": n[1],
                             "nz": n[2], "element": e})
    pts = f.work / "element_points.csv"
    hradlib.write_csv(pts, pts_rows)
    ref = f.work / "element_reference.csv"
    if not ref.exists():
        hradlib.run([hradlib.tool("hrad"), "reference", "cornell", "--points", pts, "--out",
                     f.work / "element_reference.part.csv", "--min-paths", f.q(512, 4096), "-q"]
                    + (["--threads", f.args.threads] if f.args.threads else []))
        (f.work / "element_reference.part.csv").replace(ref)
    refrows = hradlib.read_csv(ref)
    by_el = {}
    for r in refrows:
        b = np.array([float(r["B_r"]), float(r["B_g"]), float(r["B_b"])])
        se = np.array([float(r["se_r"]), float(r["se_g"]), float(r["se_b"])])
        by_el.setdefault(int(r["element"]), []).append((b, se))
    rows = []
    for e, vals in by_el.items():
        b = np.mean([v[0] for v in vals], axis=0)
        se = np.sqrt(np.sum([v[1] ** 2 for v in vals], axis=0)) / len(vals)
        lo, hi = cd["radiosity_lower"][e], cd["radiosity_upper"][e]
        val = cd["radiosity"][e]
        lum = hradlib.luminance
        rows.append({"element": e, "level": int(cd["level"][e]), "B": lum(val),
                     "B_lower": lum(lo), "B_upper": lum(hi), "reference": lum(b),
                     "reference_se": lum(se), "width": lum(hi) - lum(lo),
                     "true_error": abs(lum(val) - lum(b)),
                     "inside": int(lum(lo) - 3 * lum(se) <= lum(b) <= lum(hi) + 3 * lum(se))})
    f.csv("bounds.csv", rows)
    w = np.array([r["width"] for r in rows])
    err = np.array([r["true_error"] for r in rows])
    se = np.array([r["reference_se"] for r in rows])
    inside = np.mean([r["inside"] for r in rows])
    # Bounds that are true but 100x the error say little: the bound width
    # against the error per element, and the share of elements whose width is
    # within 2x of the error (width <= 2 |B - reference|).
    tight = float(np.mean((w <= 2 * err) & (err > 0))) if len(w) else 0.0
    levels = np.array([r["level"] for r in rows])
    fig, (ax, hx) = plt.subplots(1, 2, figsize=(10, 4.2),
                                 gridspec_kw={"width_ratios": [1.15, 1]})
    lo = max(min(w[w > 0].min(initial=1), err[err > 0].min(initial=1)), 1e-9)
    hi = max(w.max(), err.max())

    def points(cmap, norm):
        return ax.scatter(np.maximum(w, lo), np.maximum(err, lo), c=levels, s=7, cmap=cmap,
                          norm=norm, linewidths=0)

    discrete_colorbar(fig, points, levels, "element level", ax=ax, pad=0.02)
    ax.plot([lo, hi], [lo, hi], "k-", lw=0.6, label="error = width")
    ax.plot([lo, hi], [lo / 2, hi / 2], "k--", lw=0.6,
            label="error = width / 2 (bound within 2x above it)")
    ax.axhline(np.median(se), color="0.4", lw=0.6, ls=":",
               label="median standard error of the reference")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"bound width $B_{hi} - B_{lo}$ (luminance, W/m$^2$)")
    ax.set_ylabel(r"true error $|B - B_{ref}|$ (luminance, W/m$^2$)")
    ax.grid(True, which="major")
    log_ticks(ax)
    ax.legend(loc="upper left")
    ax.set_title(f"{len(rows)} elements: reference inside the bounds for {100 * inside:.0f}%")

    # How many times wider than the error each bound is.
    ratio = w[err > 0] / err[err > 0]
    if len(ratio):
        edges = np.logspace(math.floor(math.log10(max(ratio.min(), 1e-3))),
                            math.ceil(math.log10(max(ratio.max(), 10))), 40)
        hx.hist(ratio, bins=edges, color="0.55", edgecolor="black", linewidth=0.3)
        hx.axvline(2.0, color="black", lw=0.8, ls="--")
        hx.text(2.0, hx.get_ylim()[1] * 0.95, f"  within 2x: {100 * tight:.0f}%", va="top",
                ha="left")
        hx.axvline(float(np.median(ratio)), color="black", lw=0.8, ls=":")
        hx.text(float(np.median(ratio)), hx.get_ylim()[1] * 0.85,
                f"  median {np.median(ratio):.3g}x", va="top", ha="left")
    hx.set_xscale("log")
    log_ticks(hx, "x")
    hx.set_xlabel("bound width / true error")
    hx.set_ylabel("elements")
    hx.set_title("Width of the bound in units of the error")
    fig.suptitle("Error bounds of the hierarchy (Lischinski et al. 1994) against "
                 "path-traced element means")
    fig.tight_layout()
    f.save(fig, "bounds.png")


def figure_sweep(f, name, csv_name, start_csv=None):
    """The sweep experiments/sweeps/NAME.toml run into OUT/fig<N>_CSV_NAME
    (what is not there yet), starting from `start_csv` (the Snakemake
    workflow's results of the same sweep) when given; returns the sweep and
    the CSV's path."""
    import sweep
    spec = sweep.load_sweep(Path(__file__).resolve().parent / "sweeps" / f"{name}.toml")
    data = f.out / f"fig{f.number}_{csv_name}"
    if start_csv and not data.exists():
        shutil.copyfile(start_csv, data)
    sweep.run_sweep(spec, data, threads=f.args.threads, work=f.work)
    f.files.append(data)
    return spec, data


def fig10(f):
    """Error against time on the furnished room for every method, each at a
    few settings from coarse to fine, judged against the room's committed
    path-traced reference (tests/data/furnished_room_reference.csv), from the
    sweep experiments/sweeps/furnished_room.toml."""
    spec, data = figure_sweep(f, "furnished_room", "furnished_room_runs.csv",
                              f.args.furnished_csv)
    metric = spec.get("metric", ERROR)
    rows = []
    for r in hradlib.read_csv(data):
        if r["status"] != "ok":
            continue
        setting = ";".join(f"{k[len('param_'):]}={v}" for k, v in r.items()
                           if k.startswith("param_") and v != "")
        rows.append({"method": r["curve"], "setting": setting, "elements": r["elements"],
                     "error_l2": float(r[metric]), "solve_seconds": float(r["time_solve"]),
                     "total_seconds": float(r["time_total"]),
                     "cpu_seconds": float(r.get("cpu_seconds") or "nan")})
    # CPU time where the sweep recorded it (a shared machine inflates the wall
    # time by its load), else the solve phase's wall time.
    key, label = (("cpu_seconds", "CPU time of the run (s, user + sys)")
                  if all(math.isfinite(x["cpu_seconds"]) for x in rows)
                  else ("solve_seconds", "solve time (s, wall)"))
    fig, ax = plt.subplots(figsize=(5.6, 4.2))
    for method in dict.fromkeys(x["method"] for x in rows):
        r = sorted((x for x in rows if x["method"] == method), key=lambda x: x[key])
        ax.loglog([x[key] for x in r], [x["error_l2"] for x in r], "o-", label=method)
    ax.set_xlabel(label)
    ax.set_ylabel("relative L2 error of vertex luminance")
    ax.grid(True, which="major")
    log_ticks(ax)
    ax.legend()
    ax.set_title("The furnished room (220 polygons, two lights)")
    fig.tight_layout()
    f.save(fig, "furnished_room.png")
    f.csv("furnished_room.csv", rows)


# The path-traced references that several figures share (3, 5 and 6 judge
# their Cornell box runs against one), made once before them:
# `figures.py references` is a job of its own in the Snakemake workflow.
SHARED_REFERENCES = ["cornell"]


def read_pfm(path):
    """Linear RGB of a portable float map as an (h, w, 3) array, top row first."""
    with open(path, "rb") as fh:
        kind = fh.readline().strip()
        w, h = (int(x) for x in fh.readline().split())
        scale = float(fh.readline())
        data = np.frombuffer(fh.read(), dtype="<f4" if scale < 0 else ">f4")
    channels = 3 if kind == b"PF" else 1
    return data.reshape(h, w, channels)[::-1].astype(float)


def texture_cost(f, texel_size, scene="cornell"):
    """Rendering cost (stats.json display.cost) of `scene` shown as textures
    at `texel_size`: the layout alone decides it, so a one-element solve at a
    tiny resolution measures it."""
    prefix = "" if scene == "cornell" else f"{Path(str(scene)).stem}_"
    s, _ = f.solve(scene, "uniform", f"{prefix}cost{texel_size:.6g}",
                   {"elements-per-patch": 1, "display": "texture", "texel-size": texel_size,
                    "resolution": 8, "spp": 1, "edge-spp": 1})
    return s["display"]["cost"]


def texel_size_for_cost(f, target, scene="cornell"):
    """The texel size whose texture display costs `target` (within 2%): cost
    is the patches' triangles plus texels / 8, texels about area / size^2."""
    size = 0.01
    base = texture_cost(f, 1.0, scene)  # every chart 2 x 2 texels: the least a texture costs
    for _ in range(8):
        cost = texture_cost(f, size, scene)
        if abs(cost - target) <= 0.02 * target:
            break
        size *= math.sqrt(max(cost - base, 1e-9) / max(target - base, 1e-9))
        size = float(f"{min(size, 1.0):.4g}")
    return size


def error_map(fig, cell, rel, lim, rmse):
    """A relative luminance error map in grid cell `cell`, symmetric colours
    within +-lim, titled by the image's relative RMSE."""
    ax = fig.add_subplot(cell)
    im = ax.imshow(rel, cmap="RdBu_r", vmin=-lim, vmax=lim)
    bare(ax)
    ax.set_title(f"relative RMSE {rmse:.3g}")
    return im


def error_map_colorbar(fig, cell, im):
    """The colour bar of the error maps, in an otherwise empty grid cell."""
    legend = fig.add_subplot(cell)
    legend.axis("off")
    fig.colorbar(im, cax=legend.inset_axes([0.7, 0.1, 0.08, 0.8]),
                 label="(Y - Y_ref) / (Y_ref + 0.01 mean Y_ref)")


def fig11(f):
    """Radiosity textures with bicubic reconstruction (Bastos, Goslin and
    Zhang 1997) against vertex colours at equal rendering cost, Cornell box.
    Vertex colours show a coarser hierarchical solution whose mesh has the
    cost; textures of the same cost sample the fine solution. Both against
    the fine solution's image, with their error maps."""
    common = {"resolution": f.q(160, 512), "spp": f.q(4, 16), "pfm": True}
    fine_eps = f.q(2e-5, 5e-6)
    _, ref_dir = f.solve("cornell", "hierarchical", "fine", {**common, "bounds-epsilon": fine_eps})
    ref = read_pfm(ref_dir / "image.pfm")
    ref_y = hradlib.luminance(ref)
    eps_list = f.q([4e-4, 1e-4], [1e-3, 3e-4, 1e-4, 3e-5])

    def judge(folder):
        img = read_pfm(Path(folder) / "image.pfm")
        y = hradlib.luminance(img)
        rel = (y - ref_y) / (ref_y + 0.01 * ref_y.mean())
        rmse = math.sqrt(((img - ref) ** 2).sum() / (ref ** 2).sum())
        return rel, rmse

    rows, maps = [], {}
    for eps in eps_list:
        v, vdir = f.solve("cornell", "hierarchical", f"vertex{eps:g}",
                          {**common, "bounds-epsilon": eps})
        cost = v["display"]["cost"]
        size = texel_size_for_cost(f, cost)
        t, tdir = f.solve("cornell", "hierarchical", f"texture{eps:g}",
                          {**common, "bounds-epsilon": fine_eps, "display": "texture",
                           "texel-size": size})
        for mode, s, folder in (("vertex", v, vdir), ("texture", t, tdir)):
            rel, rmse = judge(folder)
            maps[(mode, eps)] = (rel, folder)
            rows.append({"mode": mode, "bounds_epsilon": s["options"]["bounds-epsilon"]["value"],
                         "vertex_bounds_epsilon": eps, "texel_size": size if mode == "texture"
                         else "", "triangles": s["display"]["triangles"],
                         "texels": s["display"]["texels"], "cost": s["display"]["cost"],
                         "image_relative_rmse": rmse, "folder": str(folder)})
    f.csv("texture_vs_vertex.csv", rows)

    # Error against cost for both, and the pair at the middle cost as images.
    eps = eps_list[len(eps_list) // 2]
    fig = plt.figure(figsize=(15, 8.6))
    grid = fig.add_gridspec(2, 4, width_ratios=[1.25, 1, 1, 1])
    ax = fig.add_subplot(grid[:, 0])
    for mode, marker in (("vertex", "o-"), ("texture", "s-")):
        r = sorted((x for x in rows if x["mode"] == mode), key=lambda x: x["cost"])
        ax.loglog([x["cost"] for x in r], [x["image_relative_rmse"] for x in r], marker,
                  label="vertex colours (coarser solution)" if mode == "vertex"
                  else "bicubic texture (fine solution)")
    ax.set_xlabel("rendering cost (triangles + texels / 8)")
    ax.set_ylabel("relative RMSE of the image against the fine solution")
    ax.grid(True, which="major")
    log_ticks(ax)
    # Costs span about a decade: 1, 2, 5 x 10^k alone keep the labels apart.
    costs = [x["cost"] for x in rows]
    ax.set_xticks([m * 10 ** k for k in range(2, 7) for m in (1, 2, 5)
                   if min(costs) / 1.5 <= m * 10 ** k <= max(costs) * 1.5])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.legend()
    show_image(fig.add_subplot(grid[0, 1]), ref_dir / "image.png",
               f"fine solution, $\\varepsilon$ = {fine_eps:g}")
    lim = max(np.percentile(np.abs(maps[(m, eps)][0]), 99) for m in ("vertex", "texture"))
    lim = max(lim, 1e-4)
    for col, mode in ((2, "vertex"), (3, "texture")):
        rel, folder = maps[(mode, eps)]
        r = next(x for x in rows if x["mode"] == mode and x["vertex_bounds_epsilon"] == eps)
        what = (f"vertex colours, $\\varepsilon$ = {eps:g}" if mode == "vertex"
                else f"texture, texel {r['texel_size']:g} of the diameter")
        show_image(fig.add_subplot(grid[0, col]), Path(folder) / "image.png",
                   f"{what}\ncost {r['cost']:.0f}")
        im = error_map(fig, grid[1, col], rel, lim, r["image_relative_rmse"])
    error_map_colorbar(fig, grid[1, 1], im)
    fig.suptitle("Radiosity textures (bicubic) against vertex colours at equal rendering cost")
    f.save(fig, "texture_vs_vertex.png")


def loglog_slope(x, y):
    """Least-squares slope of log y against log x."""
    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    return float(np.polyfit(lx, ly, 1)[0])


def fig12(f):
    """Links and time against input polygons at a fixed epsilon, with and
    without clustering (issue 11's target: a log-log slope of links of at most
    1.15 with clustering), from the sweep experiments/sweeps/scaling.toml."""
    _, data = figure_sweep(f, "scaling", "scaling.csv", f.args.scaling_csv)
    rows = [r for r in hradlib.read_csv(data) if r["status"] == "ok"]
    family = {"room-boxes": "rooms (room-boxes-K)", "office": "offices (office-N)"}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    slopes = []
    for (prefix, name), marker in zip(family.items(), ("o", "s")):
        for curve, style in (("clustering", "-"), ("no clustering", "--")):
            pts = sorted((float(r["scene.patches"]), float(r["links"]),
                          float(r["time.refine_seconds"]) + float(r["time.solve_seconds"]),
                          float(r["phases.total"]), float(r["peak_memory_bytes"]))
                         for r in rows if r["curve"] == curve and r["scene"].startswith(prefix))
            if not pts:
                continue
            n, links, hier, wall, mem = (list(c) for c in zip(*pts))
            sl = loglog_slope(n, links) if len(n) > 1 else float("nan")
            st = loglog_slope(n, hier) if len(n) > 1 else float("nan")
            slopes.append({"scenes": name, "curve": curve, "sizes": len(n),
                           "polygons_min": int(n[0]), "polygons_max": int(n[-1]),
                           "links_slope": round(sl, 3), "time_slope": round(st, 3)})
            label = f"{name}, {curve}"
            axes[0].loglog(n, links, style, marker=marker, label=f"{label} (slope {sl:.2f})")
            axes[1].loglog(n, hier, style, marker=marker, label=f"{label} (slope {st:.2f})")
    for ax, what in zip(axes, ("links", "refinement + solve time (s)")):
        ax.set_xlabel("input polygons")
        ax.set_ylabel(what)
        ax.legend(fontsize=7)
    fig.suptitle("--method hierarchical, bounds oracle at a fixed epsilon (2e-5)")
    fig.tight_layout()
    f.save(fig, "scaling.png")
    f.csv("scaling_slopes.csv", slopes)


CORNELL_REFERENCE = (Path(__file__).resolve().parent.parent / "tests" / "data"
                     / "cornell_reference.csv")


def fig14(f):
    """Error against cost for each basis, after Zatz 1993 (his figures of
    error against form-factor work for constant, linear and higher orders):
    `--method hierarchical` on the Cornell box with the constant basis (and
    the linear push) and the linear, quadratic and cubic Galerkin bases, each
    over the bounds oracle's epsilon, judged at the vertices
    against the committed path-traced reference
    (tests/data/cornell_reference.csv). Cost: the CPU seconds of each run
    (user + sys; load, solve with its refinement, the error evaluation,
    `--render none`), the wall seconds of its solve phase beside them in the
    CSV, and the links, whose coupling blocks grow as (k+1)^4. A fifth
    series is the linear basis under the coefficient oracle (Zatz's own
    refinement by the change of a link's coupling against a higher-order
    estimate) over `--coefficient-epsilon`; the dotted lines are the
    constant basis's time at its default epsilon and a quarter of it, the
    budget in which the linear basis is to reach 2%. Not in the quick set
    (the cubic runs are slow)."""
    eps = f.q([4e-4, 1e-4], [1e-3, 4e-4, 2e-4, 1e-4, 5e-5, 2e-5])
    coefficient_eps = f.q([1.6e-4], [3.2e-4, 1.6e-4, 8e-5, 4e-5, 2e-5])
    bases = ["constant", "linear", "quadratic", "cubic"]
    series = [(b, "bounds", e) for b in bases for e in eps] + \
        [("linear", "coefficient", e) for e in coefficient_eps]
    rows = []

    def run(basis, oracle, e, opts, name):
        s, _ = f.solve("cornell", "hierarchical", name, {**opts, "render": "none"},
                       reference=str(CORNELL_REFERENCE))
        rows.append({"basis": basis, "oracle": oracle, "epsilon": e,
                     "elements": s["elements"],
                     "links": hradlib.summary_columns(s)["links"],
                     "vertex_error_l2": error_of(s),
                     "basis_field_error_l2": error_of(
                         s, "reference_error.basis_non_emitting.luminance.l2")
                     if basis != "constant" else "",
                     "mean_signed": error_of(
                         s, "reference_error.vertex_non_emitting.luminance.mean_signed"),
                     "solve_seconds": s["phases"]["solve"],
                     "cpu_seconds": s["cpu_seconds"], "threads": s.get("threads", "")})

    for basis, oracle, e in series:
        if oracle == "bounds":
            run(basis, oracle, e, {"basis": basis, "bounds-epsilon": e}, f"{basis}_{e:g}")
        else:
            run(basis, oracle, e, {"basis": basis, "oracle": "coefficient",
                                   "coefficient-epsilon": e}, f"{basis}_coefficient_{e:g}")
    # The constant basis at its default epsilon: the time the linear basis
    # is measured against.
    run("constant", "bounds (default)", "", {}, "constant_default")
    default = rows.pop()
    threads = sorted({str(x["threads"]) for x in rows})
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for (basis, oracle), marker in zip([(b, "bounds") for b in bases]
                                       + [("linear", "coefficient")], "osd^v"):
        r = [x for x in rows if x["basis"] == basis and x["oracle"] == oracle]
        for ax, key in zip(axes, ("cpu_seconds", "links")):
            ax.loglog([x[key] for x in r], [x["vertex_error_l2"] for x in r],
                      "-" if oracle == "bounds" else "--", marker=marker,
                      label=basis if oracle == "bounds" else f"{basis}, coefficient oracle")
    t = default["cpu_seconds"]
    axes[0].axvline(t, color="0.5", ls=":", lw=0.8)
    axes[0].axvline(t / 4, color="0.5", ls=":", lw=0.8)
    axes[0].axhline(0.02, color="0.5", ls=":", lw=0.8)
    axes[0].annotate(f"constant default\n({100 * default['vertex_error_l2']:.2f}%)", (t, 0.032),
                     fontsize=7, ha="right")
    axes[0].annotate("1/4 of it ", (t / 4, 0.032), fontsize=7, ha="right")
    rows.append(default)
    nthreads = "/".join(threads) + (" thread" if threads == ["1"] else " threads")
    for ax, what in zip(axes, (f"CPU time of the run (s, user + sys, {nthreads})", "links")):
        ax.set_xlabel(what)
        ax.set_ylabel("relative L2 error of vertex luminance")
        ax.grid(True, which="major")
        log_ticks(ax)
        ax.legend(loc="lower left")
    fig.suptitle("--method hierarchical on the Cornell box by basis: vertex error against the "
                 "path-traced reference\n(non-emitting points; bounds oracle, epsilon "
                 f"{max(eps):g} to {min(eps):g}; coefficient oracle {max(coefficient_eps):g} to "
                 f"{min(coefficient_eps):g})")
    fig.tight_layout()
    f.save(fig, "error_by_basis.png")
    f.csv("error_by_basis.csv", rows)


def reference_image(f, scene, resolution, min_paths):
    """`hrad reference --image`: the path-traced radiance at the camera's pixel
    centres (OUT/work/references, reused), and its table of pixels."""
    folder = f.out / "work" / "references"
    folder.mkdir(parents=True, exist_ok=True)
    stem = Path(str(scene)).stem or "scene"
    key = json.dumps([hradlib.scene_digest(scene), resolution, min_paths])
    import hashlib
    path = folder / f"{stem}-image-{hashlib.sha1(key.encode()).hexdigest()[:10]}.pfm"
    if not path.exists():
        part = path.with_name("part-" + path.name)
        cmd = [hradlib.tool("hrad"), "reference", scene, "--image", resolution, "--min-paths",
               min_paths, "--out", part, "-q"]
        if f.args.threads:
            cmd += ["--threads", f.args.threads]
        hradlib.run(cmd)
        shutil.move(part.with_suffix(".csv"), path.with_suffix(".csv"))
        shutil.move(part, path)
    return path


def tone_map(img, exposure):
    """Linear radiance to sRGB as hrad's PNGs are (clamp tone map, IEC 61966-2-1)."""
    x = np.clip(img * exposure, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def display_modes(f, scene, title, eps, prefix):
    """Figure 15's runs on one scene: the solution shown as vertex colours,
    higher-order cells and textures at several budgets, each image judged
    against the path-traced pixels. Returns the rows (display_modes.csv),
    the three images set side by side and their error maps, the reference
    image and its exposure."""
    res = f.q(32, 160)
    paths = f.q(1024, 4096)
    basis = f.q("linear", "quadratic")
    ref_path = reference_image(f, scene, str(res), paths)
    ref = read_pfm(ref_path)
    table = hradlib.read_csv(ref_path.with_suffix(".csv"))
    common = {"basis": basis, "resolution": res, "spp": 1, "edge-spp": 1, "pfm": True,
              "render": "smooth"}
    v, vdir = f.solve(scene, "hierarchical", f"{prefix}vertex",
                      {**common, "bounds-epsilon": eps})
    cells = hradlib.read_polydata(vdir / "mesh.vtp")["cell"]
    emitting = {int(p) for p, e in zip(cells["patch_id"], cells["emission"]) if max(e) > 0}
    # The pixels that see a reflecting surface: the error's support.
    mask = np.zeros(ref.shape[:2], bool)
    se = []
    for r in table:
        if int(r["patch_id"]) in emitting:
            continue
        mask[int(r["py"]), int(r["px"])] = True
        b = hradlib.luminance([float(r["B_r"]), float(r["B_g"]), float(r["B_b"])])
        s = hradlib.luminance([float(r["se_r"]), float(r["se_g"]), float(r["se_b"])])
        se.append((b, s))
    ref_y = hradlib.luminance(ref)
    # The reference's own noise in the same measure: sqrt(sum se^2 / sum B^2).
    noise = math.sqrt(sum(s * s for _, s in se) / sum(b * b for b, _ in se))
    exposure = 0.9 / np.percentile(ref_y[mask], 99)

    def judge(folder):
        y = hradlib.luminance(read_pfm(Path(folder) / "image.pfm"))
        d = y - ref_y
        rmse = math.sqrt((d[mask] ** 2).sum() / (ref_y[mask] ** 2).sum())
        rel = np.where(mask, d / (ref_y + 0.01 * ref_y[mask].mean()), np.nan)
        return rel, rmse

    rows = []

    def add(mode, s, folder, budget):
        rel, rmse = judge(folder)
        d = s["display"]
        rows.append({"scene": title, "mode": mode, "budget": budget, "bounds_epsilon":
                     s["options"]["bounds-epsilon"]["value"], "elements": s["elements"],
                     "triangles": d["triangles"], "texels": d["texels"], "nodes": d["nodes"],
                     "cost": d["cost"], "image_relative_rmse": rmse,
                     "reference_noise": noise, "folder": str(folder)})
        return rel

    maps = {}
    maps["vertex"] = add("vertex", v, vdir, "leaves")
    target = v["display"]["cost"]
    # Vertex colours cost their mesh: the cheaper points are coarser solves.
    for k in f.q([8], [4, 16, 64]):
        s, folder = f.solve(scene, "hierarchical", f"{prefix}vertex_eps{k}",
                            {**common, "bounds-epsilon": eps * k})
        add("vertex", s, folder, f"epsilon x {k}")
    # Higher-order cells: every cut of the trees, from one cell per patch to
    # the leaves (a deeper cut than the deepest leaf is the leaves).
    ho = []
    for depth in f.q([0, 1], [0, 1, 2, 3, 4, 5]) + [-1]:
        s, folder = f.solve(scene, "hierarchical", f"{prefix}ho{depth}",
                            {**common, "bounds-epsilon": eps, "display": "higher-order",
                             "higher-order-depth": depth})
        cut = s["display"]["higher_order_cut"]
        if depth >= 0 and cut == -1:
            continue  # no leaf below this depth: the leaves, added last
        ho.append((s["display"]["cost"], depth, add("higher-order", s, folder,
                                                   f"depth {depth}" if depth >= 0
                                                   else "leaves")))
    # The cut whose cost is nearest the vertex display's (in ratio).
    _, ho_depth, maps["higher-order"] = min(ho, key=lambda x: abs(math.log(x[0] / target)))
    # Textures at the costs of the vertex points (and of the higher-order
    # ones), where a texture can cost that little (2 x 2 texels a patch).
    least = texture_cost(f, 1.0, scene)
    costs = sorted({round(r["cost"]) for r in rows} | {round(target)} if not f.quick
                   else {round(target), round(max(target / 5, 1.1 * least))})
    tex = {}
    for c in (c for c in costs if c > 1.05 * least):
        size = texel_size_for_cost(f, c, scene)
        if size in tex:
            continue
        s, folder = f.solve(scene, "hierarchical", f"{prefix}texture{size:.6g}",
                            {**common, "bounds-epsilon": eps, "display": "texture",
                             "texel-size": size})
        tex[size] = (s["display"]["cost"], add("texture", s, folder, f"texel {size:g}"))
    tex_size = min(tex, key=lambda z: abs(math.log(tex[z][0] / target)))
    maps["texture"] = tex[tex_size][1]

    def row(mode, budget):
        return next(x for x in rows if x["mode"] == mode and x["budget"] == budget)

    shown = {"vertex": row("vertex", "leaves"),
             "higher-order": row("higher-order", f"depth {ho_depth}" if ho_depth >= 0
                                 else "leaves"),
             "texture": row("texture", f"texel {tex_size:g}")}
    for r in rows:  # the three set side by side as images
        r["shown"] = int(any(r is x for x in shown.values()))
    titles = {"vertex": f"vertex colours ({v['elements']} elements)",
              "higher-order": "higher-order cells, " + (f"cut at depth {ho_depth}"
                                                        if ho_depth >= 0 else "leaves"),
              "texture": f"bicubic texture, texel {tex_size:g} of the diameter"}
    return {"rows": rows, "shown": shown, "maps": maps, "titles": titles, "ref": ref,
            "exposure": exposure, "noise": noise, "target": target, "basis": basis,
            "eps": eps, "title": title, "paths": paths}


def fig15(f):
    """Vertex colours against higher-order cells against radiosity textures at
    equal rendering cost (issue 12), on the Cornell box and the furnished
    room: one Galerkin solution of each (`--method hierarchical --basis
    quadratic`) shown three ways, each at several budgets of the documented
    cost model (triangles + --texel-cost per texel or node): vertex colours
    on its mesh (the budget: the mesh, so coarser solves of the same basis
    give the cheaper points), the basis's own field on its Lagrange cells at
    each cut of the element trees (`--display higher-order
    --higher-order-depth`), and bicubic textures of the solution at texel
    sizes matched to those costs (`--display texture --texel-size`). Each
    image is judged pixel by pixel against the path-traced radiance at the
    same pixel centres (`hrad reference --image`): the relative RMSE of
    luminance over the pixels that see a non-emitting surface, with the
    reference's own noise beside it."""
    runs = [display_modes(f, "cornell", "Cornell box", f.q(1e-3, 2e-5), ""),
            display_modes(f, str(SCENES / "furnished_room.toml"), "furnished room",
                          f.q(2e-3, 1e-4), "furnished_")]
    f.csv("display_modes.csv", [r for run in runs for r in run["rows"]])
    fig = plt.figure(figsize=(17, 7.6 * len(runs)))
    grid = fig.add_gridspec(2 * len(runs), 5, width_ratios=[1.5, 1, 1, 1, 1])
    labels = {"vertex": "vertex colours (mesh of each solve)",
              "higher-order": "cells of the basis (cuts of the trees)",
              "texture": "bicubic texture (texel size)"}
    for k, run in enumerate(runs):
        top, rows, shown = 2 * k, run["rows"], run["shown"]
        ax = fig.add_subplot(grid[top:top + 2, 0])
        for mode, marker in (("vertex", "o-"), ("higher-order", "d-"), ("texture", "s-")):
            r = sorted((x for x in rows if x["mode"] == mode), key=lambda x: x["cost"])
            ax.loglog([x["cost"] for x in r], [x["image_relative_rmse"] for x in r], marker,
                      label=labels[mode])
        ax.axhline(run["noise"], color="0.5", ls=":",
                   label=f"path-traced reference's noise ({run['noise']:.2g})")
        ax.axvline(run["target"], color="0.7", lw=0.8)
        ax.set_xlabel("rendering cost (triangles + texels / 8 + nodes / 8)")
        ax.set_ylabel("relative RMSE of luminance against the path-traced image")
        ax.grid(True, which="major")
        log_ticks(ax)
        ax.legend(fontsize=8)
        ax.set_title(f"{run['title']}, {run['basis']} basis, "
                     f"$\\varepsilon$ = {run['eps']:g}")
        show = fig.add_subplot(grid[top, 1])
        show.imshow(tone_map(run["ref"], run["exposure"]))
        bare(show)
        show.set_title(f"path-traced, {run['paths']} paths per pixel")
        lim = max(np.nanpercentile(np.abs(m), 99) for m in run["maps"].values())
        lim = max(lim, 1e-4)
        for col, mode in enumerate(("vertex", "higher-order", "texture"), start=2):
            r = shown[mode]
            axi = fig.add_subplot(grid[top, col])
            axi.imshow(tone_map(read_pfm(Path(r["folder"]) / "image.pfm"), run["exposure"]))
            bare(axi)
            axi.set_title(f"{run['titles'][mode]}\ncost {r['cost']:.0f}")
            im = error_map(fig, grid[top + 1, col], run["maps"][mode], lim,
                           r["image_relative_rmse"])
        error_map_colorbar(fig, grid[top + 1, 1], im)
    fig.suptitle("One Galerkin solution shown as vertex colours, higher-order cells and "
                 "radiosity textures at equal rendering cost")
    fig.tight_layout()
    f.save(fig, "display_modes.png")


def references(f):
    lines = [f"{scene}\t{f.reference(scene)}\n" for scene in SHARED_REFERENCES]
    listing = f.out / "references.txt"
    listing.write_text("".join(lines))
    f.files.append(listing)


FIGURES = {1: fig1, 2: fig2, 3: fig3, 4: fig4, 5: fig5, 6: fig6, 7: fig7, 8: fig8, 9: fig9,
           10: fig10, 11: fig11, 12: fig12, 14: fig14, 15: fig15}
QUICK_FIGURES = [n for n in sorted(FIGURES) if n not in (10, 12, 14)]
def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__)
    ap.add_argument("figures", nargs="+",
                    help="figure numbers 1-12, 14 and 15, `all`, `quick` (all but 10, 12 and 14), or "
                         "`references` (only the shared references, listed in "
                         "OUT/references.txt)")
    ap.add_argument("--out", default="figures", help="output folder (default figures/)")
    ap.add_argument("--quick", action="store_true", help="small settings (the CI set)")
    ap.add_argument("--threads", type=int, help="--threads of every hrad run")
    ap.add_argument("--sweep-csv",
                    help="figure 8 starts from this results CSV of its sweep (cornell.toml, "
                         "quick.toml with --quick) and runs only what it lacks")
    ap.add_argument("--furnished-csv",
                    help="figure 10 starts from this results CSV of its sweep "
                         "(furnished_room.toml) and runs only what it lacks")
    ap.add_argument("--scaling-csv",
                    help="figure 12 starts from this results CSV of its sweep (scaling.toml) "
                         "and runs only what it lacks")
    ap.add_argument("--dm-method", default="hierarchical-dm",
                    help="method name of hierarchical radiosity with discontinuity meshing")
    a = ap.parse_args()
    if a.figures == ["references"]:
        f = Figure("refs", a.out, a.quick, a)
        references(f)
        print("references: " + ", ".join(str(p) for p in f.files), flush=True)
        return
    numbers = []
    for x in a.figures:
        if x == "all":
            numbers += sorted(FIGURES)
        elif x == "quick":
            numbers += QUICK_FIGURES
        elif x.isdigit() and int(x) in FIGURES:
            numbers.append(int(x))
        else:
            ap.error(f"unknown figure '{x}' (1-12, 14, 15, all, quick)")
    failed = []
    for n in dict.fromkeys(numbers):
        fig = Figure(n, a.out, a.quick, a)
        t0 = time.monotonic()
        try:
            FIGURES[n](fig)
        except Exception as e:  # one failed figure does not stop the others
            traceback.print_exc()
            print(f"figure {n}: failed: {e}", file=sys.stderr)
            failed.append(n)
            continue
        # The list of files written, last: a complete list means a complete
        # figure (the target of the Snakemake workflow).
        manifest = Path(a.out) / f"fig{n}_files.txt"
        manifest.write_text("".join(f"{p.name}\n" for p in fig.files))
        print(f"figure {n}: {time.monotonic() - t0:.1f} s: "
              + ", ".join(str(p) for p in fig.files), flush=True)
    if failed:
        sys.exit(f"figures failed: {failed}")


if __name__ == "__main__":
    main()
