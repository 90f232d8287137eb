"""The look of hrad's figures, shared by figures.py and sweep.py: the plain
style of the radiosity papers (thin black axes, serif text, no box around
legends), log axes labelled often enough to be read, discrete colour bars for
integer quantities, and image or mesh panels without axes.
"""

import math

import matplotlib
import numpy as np
from matplotlib import ticker

STYLE = {
    "font.family": "serif",
    "font.serif": ["DejaVu Serif", "Times New Roman", "Times"],
    "mathtext.fontset": "dejavuserif",
    "font.size": 9,
    "axes.titlesize": 9,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.minor.width": 0.4,
    "ytick.minor.width": 0.4,
    "lines.linewidth": 1.0,
    "lines.markersize": 3.5,
    "legend.frameon": False,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.35,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.03,
    # TrueType fonts in the PDFs (type 42), as journals ask, not Type 3.
    "pdf.fonttype": 42,
}


def apply():
    matplotlib.rcParams.update(STYLE)


def _plain(v, _pos=None):
    """A tick label as a plain number (0.002, 50, 1000), as a power of ten
    outside [1e-4, 1e5)."""
    if v <= 0 or not math.isfinite(v):
        return ""
    if 1e-4 <= v < 1e5:
        return f"{v:.6g}"
    s = f"{v:.3g}"
    if "e" in s:
        m, e = s.split("e")
        m = "" if m == "1" else m + r"\times"
        return rf"${m}10^{{{int(e)}}}$"
    return s


def log_ticks(ax, axis="both"):
    """Labelled ticks on a log axis at 1, 2, 5 x 10^k where it spans fewer
    than three decades (more below 1.3 decades) (matplotlib labels only the powers of ten, which leaves
    a short axis with one number or none), at the powers of ten otherwise."""
    for name in ("x", "y") if axis == "both" else (axis,):
        a = ax.xaxis if name == "x" else ax.yaxis
        if (ax.get_xscale() if name == "x" else ax.get_yscale()) != "log":
            continue
        lo, hi = (ax.get_xlim() if name == "x" else ax.get_ylim())
        lo, hi = min(lo, hi), max(lo, hi)
        if not (lo > 0 and hi > lo):
            continue
        decades = math.log10(hi / lo)
        if decades < 0.5:
            subs = tuple(float(k) for k in range(1, 10))
        elif decades < 1.3:
            subs = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 7.0)
        elif decades < 3:
            subs = (1.0, 2.0, 5.0)
        else:
            subs = (1.0,)
        # Past six decades every power of ten is too many labels: at most 8.
        a.set_major_locator(ticker.LogLocator(base=10, subs=subs,
                                              numticks=30 if decades < 6 else 8))
        a.set_major_formatter(ticker.FuncFormatter(_plain))
        a.set_minor_locator(ticker.LogLocator(base=10, subs=np.arange(1, 10), numticks=30))
        a.set_minor_formatter(ticker.NullFormatter())


def discrete_colorbar(fig, mappable_fn, values, label, cmap="viridis", **kw):
    """A colour bar with one swatch and one label per integer in `values`.
    `mappable_fn(cmap, norm)` draws the data and returns its mappable."""
    values = np.asarray(values, dtype=int)
    lo, hi = (int(values.min()), int(values.max())) if values.size else (0, 0)
    bounds = np.arange(lo, hi + 2) - 0.5
    cm = matplotlib.colormaps[cmap].resampled(max(hi - lo + 1, 1))
    norm = matplotlib.colors.BoundaryNorm(bounds, cm.N)
    m = mappable_fn(cm, norm)
    ticks = np.arange(lo, hi + 1)
    if len(ticks) > 12:  # every k-th level labelled, every swatch kept
        ticks = ticks[:: int(math.ceil(len(ticks) / 12))]
    cb = fig.colorbar(m, ticks=ticks, label=label, **kw)
    cb.ax.minorticks_off()
    return m, cb


def bare(ax):
    """A picture panel (an image, a mesh seen from above): no ticks, no frame."""
    ax.set_xticks([])
    ax.set_yticks([])
    for s in ax.spines.values():
        s.set_visible(False)
