#!/usr/bin/python3
"""Error-versus-cost sweeps: run `hrad solve` over the scenes, methods and
parameter ranges of a sweep file, one CSV row per run, and plot error against
time, links and elements (log-log, one curve per method).

    experiments/sweep.py experiments/sweeps/cornell.toml --out results/cornell.csv
    experiments/sweep.py --plot results/cornell.csv --plots results/cornell/

A sweep file (TOML):

    scenes = ["cornell", "room:16"]       # built-in, .obj/.toml, or room:K (generated)
    metric = "reference_error.vertex_non_emitting.luminance.l2"   # y of the plots

    [options]                             # given to every run (any `hrad solve` option)
    render = "none"

    [reference]                           # path-traced reference per scene, cached
    per_patch = 8                         # sample-points --per-patch
    min_paths = 1024                      # reference --min-paths
    target_error = 0.0                    # reference --target-error
    # or: reference = "tests/data/x.csv"  # a committed `hrad reference` CSV
    # (one scene), or reference = false   # no errors

Scene files and a reference CSV are found relative to the repository root
when they are not where the command runs.

    [[run]]                               # one block per curve
    method = "uniform"
    label = "uniform"                     # curve name; default the method
    [run.params]                          # lists are swept (Cartesian product)
    elements-per-patch = [4, 16, 64]
    shadow-rays = 16

A run is identified by scene, method and parameters (the `run_id` column);
runs already in the CSV are skipped, so an interrupted sweep resumes. Each row
is written as soon as its run ends. A run that fails is recorded with
status=failed and its message, and is retried only with --retry-failed.
"""

import argparse
import itertools
import math
import resource
import sys
import tempfile
import time
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import hradlib  # noqa: E402

DEFAULT_METRIC = "reference_error.vertex_non_emitting.luminance.l2"
ROOT = Path(__file__).resolve().parent.parent
FIRST_COLUMNS = ["run_id", "status", "curve", "scene", "method"]


def fail(msg):
    """End with one line on stderr and exit code 1, as hrad does."""
    print(f"sweep: error: {msg}", file=sys.stderr)
    sys.exit(1)


def check_scenes(path, where, scenes):
    if not isinstance(scenes, list) or not scenes or \
            not all(isinstance(s, str) and s for s in scenes):
        fail(f"{path}: {where}`scenes` must be a non-empty list of scene names")
    for s in scenes:
        try:
            hradlib.check_scene_name(s)
        except ValueError as e:
            fail(f"{path}: {where}{e}")


def load_sweep(path):
    try:
        with open(path, "rb") as f:
            sweep = tomllib.load(f)
    except OSError as e:
        fail(f"{path}: cannot read: {e.strerror}")
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        fail(f"{path}: not valid TOML: {e}")
    known = {"scenes", "metric", "options", "reference", "run", "threads"}
    unknown = set(sweep) - known
    if unknown:
        fail(f"{path}: unknown keys {sorted(unknown)} (known: {sorted(known)})")
    if not sweep.get("scenes") or not sweep.get("run"):
        fail(f"{path}: needs `scenes` and at least one [[run]]")
    check_scenes(path, "", sweep["scenes"])
    for key in ("options",):
        if not isinstance(sweep.get(key, {}), dict):
            fail(f"{path}: `{key}` must be a table")
    ref = sweep.get("reference", {})
    if not isinstance(ref, (dict, bool, str)) or ref is True:
        fail(f"{path}: `reference` must be a table, a CSV file or false")
    if not isinstance(sweep.get("metric", ""), str):
        fail(f"{path}: `metric` must be a string")
    threads = sweep.get("threads", 1)
    if not isinstance(threads, int) or isinstance(threads, bool) or threads < 1:
        fail(f"{path}: `threads` must be a positive integer")
    if not isinstance(sweep["run"], list) or not all(isinstance(r, dict) for r in sweep["run"]):
        fail(f"{path}: `run` must be [[run]] blocks")
    for i, r in enumerate(sweep["run"]):
        if "method" not in r:
            fail(f"{path}: [[run]] number {i + 1} has no method")
        bad = set(r) - {"method", "label", "params", "scenes"}
        if bad:
            fail(f"{path}: [[run]] number {i + 1}: unknown keys {sorted(bad)}")
        if not isinstance(r["method"], str) or not isinstance(r.get("label", ""), str):
            fail(f"{path}: [[run]] number {i + 1}: `method` and `label` must be strings")
        if not isinstance(r.get("params", {}), dict):
            fail(f"{path}: [[run]] number {i + 1}: `params` must be a table")
        if "scenes" in r:
            check_scenes(path, f"[[run]] number {i + 1}: ", r["scenes"])
    if isinstance(ref, str):
        if not in_repository(ref).is_file():
            fail(f"{path}: reference file '{ref}' not found")
        if len(sweep["scenes"]) != 1 or any("scenes" in r for r in sweep["run"]):
            fail(f"{path}: a reference file belongs to one scene: give one in `scenes`")
    return sweep


def in_repository(name):
    """`name` where the command runs, else relative to the repository root."""
    p = Path(name)
    return p if p.exists() or p.is_absolute() or not (ROOT / p).exists() else ROOT / p


def expand(block):
    """The parameter sets of a [[run]] block: the Cartesian product of its lists."""
    params = block.get("params", {})
    keys = sorted(params)
    values = [v if isinstance(v, list) else [v] for v in (params[k] for k in keys)]
    for combo in itertools.product(*values):
        yield dict(zip(keys, combo))


def run_id(scene, method, params):
    p = ";".join(f"{k}={params[k]}" for k in sorted(params))
    return f"{scene}|{method}|{p}"


def runs_of(sweep):
    for block in sweep["run"]:
        for scene in block.get("scenes", sweep["scenes"]):
            for params in expand(block):
                yield scene, block["method"], block.get("label", block["method"]), params


def scene_reference(sweep, scene, path, work):
    """The cached path-traced reference of one sweep scene (None with
    `reference = false`): shared by every run on the scene."""
    ref_opts = sweep.get("reference", {})
    if ref_opts is False:
        return None
    if isinstance(ref_opts, str):
        return str(in_repository(ref_opts))
    return hradlib.reference(path, Path(work) / "references",
                             per_patch=ref_opts.get("per_patch", 8),
                             min_paths=ref_opts.get("min_paths", 1024),
                             target_error=ref_opts.get("target_error", 0.0),
                             seed=ref_opts.get("seed", 1))


def make_references(sweep, work, listing):
    """Every scene's reference, a job of its own before the runs (the
    Snakemake workflow's sweep_references); their paths listed in `listing`."""
    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    lines = []
    for scene in sweep["scenes"]:
        ref = scene_reference(sweep, scene,
                              str(in_repository(hradlib.resolve_scene(scene, work))), work)
        lines.append(f"{scene}\t{ref or ''}\n")
        print(f"reference of {scene}: {ref}", flush=True)
    Path(listing).write_text("".join(lines))


def run_sweep(sweep, out_csv, retry_failed=False, threads=None, dry_run=False, work=None):
    """Run what is not yet in `out_csv`. Generated scenes, references and
    the runs' temporary folders go to `work` (default: the CSV's path without
    its suffix, results/x.csv -> results/x/)."""
    out_csv = Path(out_csv)
    work = Path(work) if work else out_csv.with_suffix("")
    work.mkdir(parents=True, exist_ok=True)
    table = hradlib.ResultsCsv(out_csv, FIRST_COLUMNS)
    if retry_failed:
        table.rows = [r for r in table.rows if r.get("status") != "failed"]
        table.ids = {r["run_id"] for r in table.rows}
    common = sweep.get("options", {})
    threads = threads or sweep.get("threads")
    todo = [r for r in runs_of(sweep) if run_id(r[0], r[1], r[3]) not in table]
    print(f"sweep: {len(todo)} runs to do, {len(table.rows)} already in {out_csv}")
    refs = {}
    for n, (scene, method, label, params) in enumerate(todo, 1):
        rid = run_id(scene, method, params)
        print(f"[{n}/{len(todo)}] {rid}", flush=True)
        if dry_run:
            continue
        path = str(in_repository(hradlib.resolve_scene(scene, work)))
        if scene not in refs:  # `reference = false`: None, no errors
            refs[scene] = scene_reference(sweep, scene, path, work)
        row = {"run_id": rid, "curve": label, "scene": scene, "method": method}
        row.update({"param_" + k: v for k, v in params.items()})
        options = dict(common)
        options.update(params)
        t0 = time.monotonic()
        cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        try:
            with tempfile.TemporaryDirectory(dir=work) as tmp:
                stats = hradlib.solve(path, method, Path(tmp) / "out", options,
                                      reference=refs.get(scene), threads=threads)
            row["status"] = "ok"
            row.update(hradlib.summary_columns(stats))
            row.update(hradlib.flatten(stats))
        except RuntimeError as e:
            row["status"] = "failed"
            row["message"] = str(e).replace("\n", " ")[:500]
            print(f"  failed: {row['message']}", file=sys.stderr)
        row["wall_seconds"] = round(time.monotonic() - t0, 3)
        # CPU of the run (user + sys of hrad and its threads): on a shared
        # machine the wall time says more of the load than of the method.
        cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        row["cpu_seconds"] = round(cpu1.ru_utime - cpu0.ru_utime + cpu1.ru_stime - cpu0.ru_stime,
                                   3)
        table.add(row)
    return table


def plot(csv_path, out_dir, metric=DEFAULT_METRIC, scene=None):
    """error against time, links and elements, log-log, one curve per method
    (the `curve` column) and one figure per scene. Returns the files written."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import plotstyle
    plotstyle.apply()

    rows = [r for r in hradlib.read_csv(csv_path) if r.get("status") == "ok"]
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    scenes = [scene] if scene else sorted({r["scene"] for r in rows})
    # Cost: the solve phase (meshing, form factors or links, iterations), without
    # loading, output and the comparison with the reference.
    axes_def = [("time_solve", "solve time (s)"), ("links", "links"), ("elements", "elements")]
    for sc in scenes:
        mine = [r for r in rows if r["scene"] == sc]
        fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
        curves = sorted({r["curve"] for r in mine})
        # One colour per curve in every panel (methods without links, such as
        # progressive, leave the links panel without their curve).
        colour = {c: plt.cm.tab10(i % 10) for i, c in enumerate(curves)}
        for ax, (xkey, xlabel) in zip(axes, axes_def):
            for curve in curves:
                pts = sorted((hradlib.number(r.get(xkey)), hradlib.number(r.get(metric)))
                             for r in mine if r["curve"] == curve)
                pts = [(x, y) for x, y in pts if x > 0 and y > 0]
                if pts:
                    ax.loglog(*zip(*pts), "o-", label=curve, color=colour[curve])
            ax.set_xlabel(xlabel)
            ax.grid(True, which="major")
            plotstyle.log_ticks(ax)
        axes[0].set_ylabel(hradlib.metric_label(metric).replace(" (", "\n(", 1))
        axes[0].legend()
        fig.suptitle(f"{sc}: error against cost")
        fig.tight_layout()
        stem = sc.replace(":", "").replace("/", "_").replace(".", "_")
        f = out_dir / f"error_vs_cost_{stem}.png"
        fig.savefig(f, dpi=300)
        fig.savefig(f.with_suffix(".pdf"))
        plt.close(fig)
        written += [f, f.with_suffix(".pdf")]
    return written


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sweep", nargs="?", help="sweep file (TOML)")
    ap.add_argument("--out", help="results CSV (appended to; existing runs are skipped)")
    ap.add_argument("--plots", help="folder for the error-against-cost plots")
    ap.add_argument("--plot", metavar="CSV", help="only plot an existing results CSV")
    ap.add_argument("--metric", help=f"column on the y axis (default {DEFAULT_METRIC})")
    ap.add_argument("--work", help="folder for generated scenes, references and runs "
                    "(default: the CSV path without .csv)")
    ap.add_argument("--threads", type=int, help="--threads of every hrad run")
    ap.add_argument("--retry-failed", action="store_true", help="run failed runs again")
    ap.add_argument("--dry-run", action="store_true", help="list the runs to do, run none")
    ap.add_argument("--references", metavar="LIST",
                    help="only compute the reference of every scene (into --work) and list "
                         "them in this file")
    a = ap.parse_args()
    if a.plot:
        for f in plot(a.plot, a.plots or Path(a.plot).with_suffix(""),
                      a.metric or DEFAULT_METRIC):
            print(f"wrote {f}")
        return
    if a.sweep and a.references:
        sweep = load_sweep(a.sweep)
        try:
            make_references(sweep, a.work or Path(a.references).parent / "work", a.references)
        except (RuntimeError, OSError, ValueError) as e:
            fail(" ".join(str(e).split()) or type(e).__name__)
        return
    if not a.sweep or not a.out:
        ap.error("give a sweep file and --out (or --plot CSV, or --references LIST)")
    sweep = load_sweep(a.sweep)
    try:
        table = run_sweep(sweep, a.out, a.retry_failed, a.threads, a.dry_run, a.work)
    except (RuntimeError, OSError, ValueError) as e:  # a reference or a scene that failed
        fail(" ".join(str(e).split()) or type(e).__name__)
    failed = sum(r.get("status") == "failed" for r in table.rows)
    print(f"sweep: {len(table.rows)} rows in {a.out}, {failed} failed")
    if a.plots and not a.dry_run:
        for f in plot(a.out, a.plots, a.metric or sweep.get("metric", DEFAULT_METRIC)):
            print(f"wrote {f}")


if __name__ == "__main__":
    main()
