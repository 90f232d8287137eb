"""Hierarchical meshes of the Cornell box floor through the Python API.

The floor's leaf elements after hierarchical radiosity with the BF oracle
at three thresholds, coloured by the luminance of their radiosity: the
refinement follows the shadows of the blocks and the light's falloff, as in
the mesh pictures of Hanrahan, Salzman and Aupperle 1991.

    PYTHONPATH=build/python python3 experiments/notebooks/hierarchical_meshes.py [OUT_DIR]

writes OUT_DIR/hierarchical_meshes.{pdf,png} (default: figures/). The
notebook hierarchical_meshes.ipynb holds the same code, cell by cell.
"""

import os
import sys

import matplotlib

if "ipykernel" not in sys.modules:
    matplotlib.use("Agg")  # headless, as CTest runs it
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import PolyCollection

import hrad

REC709 = np.array([0.2126, 0.7152, 0.0722])


def floor_elements(sol, scene):
    """The floor's leaves (the lowest patches facing up) as x-z polygons and
    their luminance."""
    up = scene.patch_normal[:, 1] > 0.99
    low = scene.patch_centroid[:, 1] <= scene.bounds[0, 1] + 1e-6 * scene.diameter
    floor = np.flatnonzero(up & low)
    mesh = sol.mesh
    off, corners, p = mesh.corner_offsets, mesh.corners, mesh.positions
    polys, lum = [], []
    for e in np.flatnonzero(np.isin(mesh.patch, floor)):
        polys.append(p[corners[off[e]:off[e + 1]]][:, [0, 2]])
        lum.append(mesh.element_radiosity[e] @ REC709)
    return polys, np.array(lum)


def main(out_dir="figures"):
    scene = hrad.load_scene("cornell")
    epsilons = [1e-3, 2e-4, 4e-5]
    runs = [(eps, hrad.solve(scene, method="hierarchical", oracle="bf", bf_epsilon=eps,
                             quiet=True)) for eps in epsilons]
    floors = [floor_elements(sol, scene) for _, sol in runs]
    vmax = max(lum.max() for _, lum in floors)

    fig, axes = plt.subplots(1, len(runs), figsize=(7.0, 2.6), constrained_layout=True)
    for ax, (eps, sol), (polys, lum) in zip(axes, runs, floors):
        pc = PolyCollection(polys, array=lum, cmap="inferno", edgecolors="white",
                            linewidths=0.15)
        pc.set_clim(0.0, vmax)
        ax.add_collection(pc)
        lo, hi = np.min([q.min(0) for q in polys], 0), np.max([q.max(0) for q in polys], 0)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(hi[1], lo[1])
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"BF ε = {eps:g}\n{len(polys)} floor elements, "
                     f"{len(sol.links['form_factor'])} links", fontsize=8)
    bar = fig.colorbar(pc, ax=axes, shrink=0.9)
    bar.set_label("luminance of the radiosity B", fontsize=8)
    bar.ax.tick_params(labelsize=7)

    os.makedirs(out_dir, exist_ok=True)
    for ext, kw in (("pdf", {}), ("png", {"dpi": 300})):
        fig.savefig(os.path.join(out_dir, f"hierarchical_meshes.{ext}"), **kw)
    # Finer thresholds refine the floor further.
    counts = [len(polys) for polys, _ in floors]
    assert counts == sorted(counts) and counts[0] < counts[-1], counts
    print(f"hierarchical_meshes: floor elements {counts} -> {out_dir}")
    return fig


if __name__ == "__main__":
    main(*sys.argv[1:])
