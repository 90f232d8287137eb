#!/usr/bin/python3
"""The Snakemake workflow (experiments/Snakefile) checked by dry runs:

1. On the repository with --config quick=1 alone: the quick set (every figure
   with --quick, the quick sweep, not the cornell one), the references as jobs
   of their own, figure 8 reading the sweep's CSV instead of running it again.
2. On a copy of the workflow whose outputs are all up to date: nothing to do;
   after touching the binary, the jobs that run it (references, sweep,
   figures) rerun and the build does not; after touching figures.py, what
   runs figures.py reruns; after touching a source, the build reruns too.

    tests/experiments/check_snakemake.py WORK_FOLDER BUILD_FOLDER
Exits 77 (skipped) when snakemake is not installed.
"""

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)


def dry_run(snakefile, directory, config):
    """The jobs a dry run would run, as {rule: count}, and its printed shell
    commands."""
    cmd = ["snakemake", "-s", str(snakefile), "-n", "-p", "--cores", "2",
           "--rerun-triggers", "mtime", "--directory", str(directory), "--config"] + \
        [f"{k}={v}" for k, v in config.items()]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout + r.stderr)
        check(False, "snakemake -n exits with 0: " + " ".join(cmd))
        return {}, ""
    jobs = {}
    table = r.stdout.split("Job stats:", 1)
    if len(table) == 2:
        for line in table[1].splitlines():
            m = re.match(r"^(\w+)\s+(\d+)\s+\d+\s+\d+$", line.strip())
            if m and m.group(1) != "total":
                jobs[m.group(1)] = int(m.group(2))
    return jobs, r.stdout


def repository_quick_set(work, build):
    config = {"quick": 1, "build": build, "out": "figures", "results": "results"}
    jobs, out = dry_run(ROOT / "experiments" / "Snakefile", work / "repo", config)
    print(f"  jobs: {jobs}")
    check(jobs.get("figure") == 11, "quick=1: eleven figure jobs")
    check(jobs.get("sweep") == 1 and "sweeps/quick.toml" in out and "cornell.toml" not in out,
          "quick=1: the quick sweep alone")
    figs = [x for x in out.splitlines() if "figures.py " in x]
    check(figs and all("--quick" in x for x in figs), "quick=1: every figures.py run has --quick")
    check(jobs.get("figure_references") == 1 and jobs.get("sweep_references") == 1,
          "the references are jobs of their own")
    fig8 = [x for x in figs if "figures.py 8 " in x]
    check(fig8 and "--sweep-csv results/quick.csv" in fig8[0],
          "figure 8 starts from the sweep's CSV")


def touch_reruns(work):
    """A copy of the workflow and its scripts with stand-in programs, sources
    and outputs, dated in the order the DAG makes them."""
    w = work / "copy"
    if w.exists():
        shutil.rmtree(w)
    exp = w / "experiments"
    (exp / "sweeps").mkdir(parents=True)
    for f in ("Snakefile", "figures.py", "hradlib.py", "sweep.py", "plotstyle.py"):
        shutil.copy(ROOT / "experiments" / f, exp / f)
    shutil.copy(ROOT / "experiments" / "sweeps" / "quick.toml", exp / "sweeps" / "quick.toml")
    (w / "core").mkdir()
    made = [w / "CMakeLists.txt", w / "core" / "scene.cpp"]
    made += [w / "build" / "bin" / p for p in ("hrad", "hrad_convergence", "hrad_hemicube_error")]
    made += [w / "figures" / "references.txt", w / "results" / "quick" / "references.txt",
             w / "results" / "quick.csv"]
    made += [w / "figures" / f"fig{n}_files.txt" for n in list(range(1, 10)) + [11, 15]]
    t0 = time.time() - 1000
    config = {"quick": 1, "build": "build", "out": "figures", "results": "results"}

    def date_all():
        for f in [exp / "sweeps" / "quick.toml"] + [exp / x for x in
                                                    ("figures.py", "hradlib.py", "sweep.py",
                                                     "plotstyle.py")]:
            os.utime(f, (t0, t0))
        for i, f in enumerate(made):
            f.parent.mkdir(parents=True, exist_ok=True)
            f.touch()
            os.utime(f, (t0 + 10 * (i + 1), t0 + 10 * (i + 1)))

    date_all()
    jobs, out = dry_run(exp / "Snakefile", w, config)
    check(jobs == {} and "Nothing to be done" in out, f"up to date: nothing to do ({jobs})")

    (w / "build" / "bin" / "hrad").touch()
    jobs, _ = dry_run(exp / "Snakefile", w, config)
    print(f"  after touch build/bin/hrad: {jobs}")
    check("build" not in jobs and jobs.get("figure") == 11 and jobs.get("sweep") == 1
          and jobs.get("figure_references") == 1 and jobs.get("sweep_references") == 1,
          "touch build/bin/hrad reruns the references, the sweep and every figure")

    date_all()
    (exp / "figures.py").touch()
    jobs, _ = dry_run(exp / "Snakefile", w, config)
    print(f"  after touch experiments/figures.py: {jobs}")
    check("build" not in jobs and jobs.get("figure") == 11 and jobs.get("figure_references") == 1,
          "touch experiments/figures.py reruns every figure and the figure references")

    date_all()
    (w / "core" / "scene.cpp").touch()
    jobs, _ = dry_run(exp / "Snakefile", w, config)
    print(f"  after touch core/scene.cpp: {jobs}")
    check(jobs.get("build") == 1 and jobs.get("figure") == 11,
          "an edited source reruns the build and what follows it")


def main():
    if shutil.which("snakemake") is None:
        print("snakemake is not installed: skipped")
        return 77
    work, build = Path(sys.argv[1]), sys.argv[2]
    work.mkdir(parents=True, exist_ok=True)
    repository_quick_set(work, build)
    touch_reruns(work)
    if failures:
        print(f"{len(failures)} checks failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
