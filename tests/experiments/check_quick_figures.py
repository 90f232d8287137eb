#!/usr/bin/python3
"""The quick figure set as a test: run experiments/figures.py quick --quick
into a fresh folder and check that every figure file is written, that the
CSVs have their columns, and that the error falls as refinement rises.

    tests/experiments/check_quick_figures.py OUT_FOLDER   (HRAD_BUILD = the build folder)
"""

import csv
import math
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ERROR = "reference_error.vertex_non_emitting.luminance.l2"
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def has_columns(path, cols):
    r = rows(path)
    missing = [c for c in cols if c not in (r[0] if r else {})]
    check(r and not missing, f"{path.name}: {len(r)} rows with columns {cols}"
          + (f" (missing {missing})" if missing else ""))
    return r


def main():
    out = Path(sys.argv[1])
    if out.exists():
        shutil.rmtree(out)
    cmd = ["/usr/bin/python3", str(ROOT / "experiments" / "figures.py"), "quick", "--quick",
           "--out", str(out), "--threads", "2"]
    print("+ " + " ".join(cmd), flush=True)
    r = subprocess.run(cmd)
    check(r.returncode == 0, "figures.py quick --quick exits with 0")

    # Every figure lists its files last; every listed file exists and is not empty.
    for n in list(range(1, 10)) + [11, 15]:
        manifest = out / f"fig{n}_files.txt"
        check(manifest.exists(), f"figure {n} completed ({manifest.name})")
        if not manifest.exists():
            continue
        names = manifest.read_text().split()
        check(any(x.endswith(".png") for x in names) and any(x.endswith(".csv") for x in names),
              f"figure {n} writes PNG and CSV: {names}")
        for x in names:
            p = out / x
            ok = p.exists() and p.stat().st_size > 0
            if ok and x.endswith(".png"):
                ok = p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
                pdf = p.with_suffix(".pdf")
                check(pdf.name in names and pdf.exists() and pdf.read_bytes()[:5] == b"%PDF-",
                      f"{x} has its vector PDF")
            check(ok, f"{x} written")
    if failures:
        return

    # Figure 8 (the sweep): every run succeeded, generic columns, and the error
    # falls as the mesh is refined (uniform) or epsilon lowered (hierarchical).
    s = has_columns(out / "fig8_error_vs_cost.csv",
                    ["run_id", "status", "curve", "scene", "method", "elements", "links", "rays",
                     "peak_memory_bytes", "time_total", "time_solve", ERROR,
                     "reference_error.cell.luminance.l1", "reference_error.vertex.luminance.max"])
    check(all(x["status"] == "ok" for x in s), "every sweep run succeeded")
    for scene in sorted({x["scene"] for x in s}):
        u = sorted((int(x["param_elements-per-patch"]), float(x[ERROR]))
                   for x in s if x["scene"] == scene and x["method"] == "uniform")
        check(len(u) >= 2 and u[-1][1] < u[0][1],
              f"{scene}: uniform error falls with elements per patch: {u}")
        h = sorted((-float(x["param_bounds-epsilon"]), float(x[ERROR]))
                   for x in s if x["scene"] == scene and x["method"] == "hierarchical")
        check(len(h) >= 2 and h[-1][1] < h[0][1],
              f"{scene}: hierarchical error falls as epsilon falls: {h}")
        check(all(float(x["links"]) > 0 for x in s if x["scene"] == scene),
              f"{scene}: every run reports its links (or form-factor nonzeros)")

    # Figure 2: links grow more slowly with scene size at fixed epsilon than
    # the n^2 interactions of a uniform mesh (Hanrahan et al. 1991).
    l2 = has_columns(out / "fig2_links.csv", ["method", "boxes", "patches", "elements", "links"])

    def slope(method):
        p = [(math.log(float(x["patches"])), math.log(float(x["links"])))
             for x in l2 if x["method"] == method]
        mx = sum(a for a, _ in p) / len(p)
        my = sum(b for _, b in p) / len(p)
        return sum((a - mx) * (b - my) for a, b in p) / sum((a - mx) ** 2 for a, _ in p)

    su, sh = slope("uniform"), slope("hierarchical")
    check(su > 1.2 and sh < su - 0.5,
          f"links against patches: uniform slope {su:.2f} (> 1.2), hierarchical {sh:.2f}")

    # Figure 3: progressive shooting converges with the number of shots.
    p3 = has_columns(out / "fig3_progressive.csv", ["shots", "ambient", "error_l2",
                                                     "unshot_fraction"])
    for amb in ("0", "1"):
        e = sorted((int(x["shots"]), float(x["error_l2"])) for x in p3 if x["ambient"] == amb)
        check(e[-1][1] < e[0][1], f"progressive (ambient {amb}): error falls with shots: {e}")
        un = sorted((int(x["shots"]), float(x["unshot_fraction"]))
                    for x in p3 if x["ambient"] == amb)
        check(all(b[1] <= a[1] for a, b in zip(un, un[1:])),
              f"progressive (ambient {amb}): unshot power never grows: {un}")

    # Figure 4: every solver converges to the direct solution; Gauss-Seidel
    # needs fewer sweeps than Jacobi (Cohen and Wallace 1993, 5.3).
    c = has_columns(out / "fig4_convergence.csv",
                    ["solver", "iterations", "seconds", "residual", "l1", "l2", "max"])
    for solver in ("jacobi", "gauss-seidel", "southwell"):
        e = sorted((int(x["iterations"]), float(x["l2"])) for x in c if x["solver"] == solver)
        check(e[-1][1] < 1e-3 * e[0][1], f"{solver}: error falls by 1e3 over the iterations")
    at = {x["solver"]: float(x["l2"]) for x in c if x["iterations"] == "10"}
    check(at["gauss-seidel"] < at["jacobi"], f"after 10 sweeps Gauss-Seidel beats Jacobi: {at}")

    # Figure 7: the hemicube error falls with resolution for every placement.
    h7 = has_columns(out / "fig7_hemicube_error.csv",
                     ["placement", "resolution", "hemicube", "analytic", "relative_error"])
    for pl in sorted({x["placement"] for x in h7}):
        e = sorted((int(x["resolution"]), float(x["relative_error"]))
                   for x in h7 if x["placement"] == pl)
        check(e[-1][1] < 0.2 * e[0][1] and e[-1][1] < 0.02,
              f"hemicube {pl}: error falls below 2% with resolution: {e[0]} -> {e[-1]}")

    # Figure 9: the solution lies within its own bounds.
    b9 = has_columns(out / "fig9_bounds.csv", ["B", "B_lower", "B_upper", "reference",
                                               "width", "true_error"])
    inside = [float(x["B_lower"]) <= float(x["B"]) * (1 + 1e-9) and
              float(x["B"]) <= float(x["B_upper"]) * (1 + 1e-9) for x in b9]
    check(all(inside), f"B_lower <= B <= B_upper for all {len(b9)} elements")

    # Figure 5: discontinuity meshing beats regular subdivision at about the
    # same element count (Lischinski et al. 1993).
    m5 = {x["method"]: x for x in has_columns(out / "fig5_meshes.csv",
                                              ["method", "elements", "error_l2"])}
    check(float(m5["hierarchical-dm"]["error_l2"]) < float(m5["hierarchical"]["error_l2"]),
          f"figure 5: hierarchical-dm error below hierarchical: "
          f"{m5['hierarchical-dm']['error_l2']} < {m5['hierarchical']['error_l2']}")

    # Figure 6: the same near the shadow boundaries, and both fall with refinement.
    near = "reference_error.vertex_near_boundaries.luminance.l2"
    r6 = has_columns(out / "fig6_dm_vs_regular.csv", ["method", "elements", "error_l2", near])
    for method in ("hierarchical", "hierarchical-dm"):
        e = sorted((int(x["elements"]), float(x["error_l2"])) for x in r6 if x["method"] == method)
        check(e[-1][1] < e[0][1], f"figure 6: {method} error falls with elements: {e}")
    h = sorted((int(x["elements"]), float(x[near])) for x in r6 if x["method"] == "hierarchical")
    d = sorted((int(x["elements"]), float(x[near])) for x in r6 if x["method"] == "hierarchical-dm")
    check(d[-1][1] < h[-1][1], f"figure 6: near shadow boundaries hierarchical-dm {d[-1]} "
          f"beats hierarchical {h[-1]}")

    # Figure 15: one solution shown three ways. Each mode's image error
    # against the path-traced pixels falls as its budget grows (a finer cut
    # of the trees, smaller texels); the images set side by side cost about
    # the same (the texture matched to the vertex display within 2%).
    d15 = has_columns(out / "fig15_display_modes.csv",
                      ["scene", "mode", "budget", "triangles", "texels", "nodes", "cost",
                       "image_relative_rmse", "reference_noise", "shown"])
    scenes = sorted({x["scene"] for x in d15})
    check(scenes == ["Cornell box", "furnished room"], f"figure 15: two scenes: {scenes}")
    for scene in scenes:
        rows = [x for x in d15 if x["scene"] == scene]
        for mode in ("vertex", "higher-order", "texture"):
            e = sorted((float(x["cost"]), float(x["image_relative_rmse"]))
                       for x in rows if x["mode"] == mode)
            check(len(e) >= 2 and e[-1][1] < e[0][1],
                  f"figure 15, {scene}: {mode} image error falls with rendering cost: {e}")
        shown = {x["mode"]: float(x["cost"]) for x in rows if x["shown"] == "1"}
        check(sorted(shown) == ["higher-order", "texture", "vertex"]
              and abs(shown["texture"] / shown["vertex"] - 1) <= 0.02,
              f"figure 15, {scene}: one image per mode, the texture at the vertex display's "
              f"cost: {shown}")
    for x in d15:
        cost = float(x["triangles"]) + (float(x["texels"]) + float(x["nodes"])) / 8
        check(abs(float(x["cost"]) - cost) <= 1e-9 * cost,
              f"figure 15: {x['mode']} {x['budget']}: cost = triangles + (texels + nodes) / 8")

    # Figure 1: one row per link, with levels and form factors.
    has_columns(out / "fig1_links.csv", ["receiver_x", "source_x", "form_factor",
                                         "receiver_level", "source_level"])


if __name__ == "__main__":
    main()
    if failures:
        print(f"{len(failures)} checks failed")
        sys.exit(1)
    print("all checks passed")
