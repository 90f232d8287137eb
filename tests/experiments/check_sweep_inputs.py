#!/usr/bin/python3
"""Bad sweep files end in one line on stderr and exit code 1, never a Python
traceback; path-traced references of a sweep are keyed by the scene's
content, so an edited scene file gets a new one.

    tests/experiments/check_sweep_inputs.py SCRATCH_FOLDER   (HRAD_BUILD = the build folder)
"""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "experiments"))
import hradlib  # noqa: E402

failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def sweep(work, name, text):
    f = work / name
    f.write_text(text)
    return subprocess.run([sys.executable, str(ROOT / "experiments" / "sweep.py"), str(f),
                           "--out", str(work / (f.stem + ".csv"))],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def main():
    work = Path(sys.argv[1])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)

    run = '\n[[run]]\nmethod = "uniform"\n'
    cases = {
        "malformed.toml": ('scenes = ["cornell"\n' + run, "not valid TOML"),
        "rooms.toml": ('scenes = ["room:100"]\n' + run, "room:100"),
        "room_name.toml": ('scenes = ["room:many"]\n' + run, "room:many"),
        "scenes_type.toml": ('scenes = "cornell"\n' + run, "`scenes` must be"),
        "params_type.toml": ('scenes = ["cornell"]\n[[run]]\nmethod = "uniform"\nparams = 3\n',
                             "`params` must be a table"),
        "binary.toml": ("scenes = [\"\xff\xfe\"\x00]\n", "not valid TOML"),
        "reference_missing.toml": ('scenes = ["cornell"]\nreference = "no_such.csv"\n' + run,
                                   "reference file 'no_such.csv' not found"),
        "reference_scenes.toml": ('scenes = ["cornell", "furnace"]\n'
                                  'reference = "tests/data/cornell_reference.csv"\n' + run,
                                  "belongs to one scene"),
    }
    for name, (text, expect) in cases.items():
        r = sweep(work, name, text)
        err = r.stderr.strip()
        check(r.returncode == 1, f"{name}: exit code 1 (got {r.returncode})")
        check("Traceback" not in r.stderr, f"{name}: no traceback")
        check(len(err.splitlines()) == 1, f"{name}: one line on stderr: {err!r}")
        check(name in err and expect in err, f"{name}: names the file and says '{expect}'")
    r = subprocess.run([sys.executable, str(ROOT / "experiments" / "sweep.py"),
                        str(work / "missing.toml"), "--out", str(work / "m.csv")],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    check(r.returncode == 1 and "Traceback" not in r.stderr and "cannot read" in r.stderr,
          f"missing file: one-line error: {r.stderr.strip()!r}")

    # References follow the scene's content: the same file edited gets a new one.
    scene = work / "box.obj"
    mtl = work / "box.mtl"

    def write_scene(rho):
        mtl.write_text(f"newmtl floor\nKd {rho} {rho} {rho}\nnewmtl light\nKd 0 0 0\nKe 5 5 5\n")
        scene.write_text("mtllib box.mtl\nv 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\n"
                         "v 4 4 5\nv 6 4 5\nv 6 6 5\nv 4 6 5\n"
                         "usemtl floor\nf 1 2 3 4\nusemtl light\nf 5 8 7 6\n")

    opts = dict(per_patch=1, min_paths=16, target_error=0.0, max_paths=16)
    write_scene(0.5)
    a = hradlib.reference(str(scene), work / "refs", **opts)
    check(hradlib.reference(str(scene), work / "refs", **opts) == a,
          "an unchanged scene reuses its reference")
    write_scene(0.6)
    b = hradlib.reference(str(scene), work / "refs", **opts)
    check(b != a, "an edited scene gets a new reference")
    check(Path(a).read_text() != Path(b).read_text(), "the new reference has new values")

    if failures:
        print(f"{len(failures)} checks failed", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
