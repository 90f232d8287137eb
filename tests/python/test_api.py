"""The Python API (experiments/python/hrad) against physics and against the
`hrad` command line: run by CTest with PYTHONPATH=build/python and HRAD_CLI.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np

import hrad

CLI = os.environ["HRAD_CLI"]


def run_cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True)


def read_vtp(path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    r = vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    pd = r.GetOutput()
    cells = {pd.GetCellData().GetArrayName(i): vtk_to_numpy(pd.GetCellData().GetArray(i))
             for i in range(pd.GetCellData().GetNumberOfArrays())
             if pd.GetCellData().GetArray(i) is not None}
    points = {pd.GetPointData().GetArrayName(i): vtk_to_numpy(pd.GetPointData().GetArray(i))
              for i in range(pd.GetPointData().GetNumberOfArrays())}
    return vtk_to_numpy(pd.GetPoints().GetData()), cells, points


class Temp(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="hrad-py-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)


class Scenes(unittest.TestCase):
    def test_builtin_cornell(self):
        s = hrad.load_scene("cornell")
        self.assertEqual(s.patch_count, len(s))
        self.assertGreater(len(s), 0)
        self.assertEqual(s.bounds.shape, (2, 3))
        self.assertAlmostEqual(s.diameter, float(np.linalg.norm(s.bounds[1] - s.bounds[0])))
        self.assertTrue(any(max(m["emission"]) > 0 for m in s.materials))
        self.assertEqual(s.patch_material.shape, (len(s),))
        self.assertTrue(np.all(s.patch_area > 0))
        # `hrad info` names the same patch count.
        info = run_cli("info", "cornell")
        self.assertEqual(info.returncode, 0, info.stderr)
        self.assertRegex(info.stdout, rf"patches\s+{len(s)}\b")

    def test_obj_toml_and_mgf_files(self):
        scenes = os.path.join(os.environ["HRAD_SOURCE"], "experiments", "scenes")
        found = {ext: sorted(f for f in os.listdir(scenes) if f.endswith(ext))
                 for ext in (".obj", ".toml", ".mgf")}
        for ext, files in found.items():
            with self.subTest(ext=ext):
                self.assertTrue(files, f"no {ext} scene in {scenes}")
                s = hrad.load_scene(os.path.join(scenes, files[0]))
                self.assertGreater(len(s), 0)

    def test_missing_scene_is_the_cli_message(self):
        with self.assertRaises(hrad.Error) as e:
            hrad.load_scene("nosuchscene")
        cli = run_cli("solve", "nosuchscene", "--render", "none")
        self.assertEqual(cli.returncode, 1)
        self.assertIn(f"hrad: error: {e.exception}", cli.stderr)
        self.assertIn("nosuchscene", str(e.exception))


class Options(unittest.TestCase):
    def test_every_cli_method_and_option(self):
        table = run_cli("solve", "--help-options-markdown")
        self.assertEqual(table.returncode, 0, table.stderr)
        names = [line.split("`--")[1].split("`")[0] for line in table.stdout.splitlines()
                 if line.startswith("| `--")]
        self.assertGreater(len(names), 30)
        self.assertEqual(sorted(set(names) - {"quiet"}),
                         sorted(set(hrad.option_names()) - {"quiet"}))
        help_text = run_cli("solve", "--help").stdout
        for m in hrad.method_names():
            self.assertIn(m, help_text)
        self.assertEqual(len(hrad.method_names()), 5)

    def assert_same_error(self, kwargs, cli_args):
        with self.assertRaises(hrad.OptionError) as e:
            hrad.solve("furnace", **kwargs)
        cli = run_cli("solve", "furnace", *cli_args, "--render", "none", "-o",
                      os.path.join(tempfile.gettempdir(), "hrad-py-never"))
        self.assertEqual(cli.returncode, 2)
        self.assertEqual(cli.stderr.splitlines()[0], str(e.exception))

    def test_bad_values_raise_the_cli_message(self):
        self.assert_same_error({"quadrature_order": 20}, ["--quadrature-order", "20"])
        self.assert_same_error({"bounds_epsilon": -1.0}, ["--bounds-epsilon", "-1.0"])
        self.assert_same_error({"method": "nosuch"}, ["--method", "nosuch"])
        self.assert_same_error({"oracle": "xx"}, ["--oracle", "xx"])
        self.assert_same_error({"tolerance": float("nan")}, ["--tolerance", "nan"])

    def test_misspelt_option_names_the_closest(self):
        self.assert_same_error({"quadratur_order": 2}, ["--quadratur-order", "2"])
        with self.assertRaises(hrad.OptionError) as e:
            hrad.solve("furnace", quadratur_order=2)
        self.assertIn("did you mean --quadrature-order?", str(e.exception))

    def test_scene_file_options_apply_as_on_the_command_line(self):
        d = tempfile.mkdtemp(prefix="hrad-py-")
        self.addCleanup(shutil.rmtree, d, ignore_errors=True)
        obj = os.path.join(os.environ["HRAD_SOURCE"], "experiments", "scenes", "cornell_box.obj")
        toml = os.path.join(d, "box.toml")
        with open(toml, "w") as f:
            f.write(f'[[mesh]]\nfile = "{obj}"\n[options]\nmethod = "uniform"\n'
                    'elements-per-patch = 2\nresolution = "8x8"\n')
        sol = hrad.solve(toml, quiet=True)
        self.assertEqual(sol.method, "uniform")
        self.assertEqual(sol.options["elements-per-patch"], {"value": 2, "source": "scene file"})
        self.assertEqual(hrad.solve(toml, method="progressive", quiet=True).method, "progressive")
        with open(os.path.join(sol.write(os.path.join(d, "out")), "stats.json")) as f:
            self.assertEqual(json.load(f)["image"]["width"], 8)
        with open(toml, "a") as f:
            f.write("quadrature-order = 99\n")
        with self.assertRaises(hrad.InputError) as e:
            hrad.solve(toml, quiet=True)
        self.assertIn(f"{toml}:7: [options]: quadrature-order", str(e.exception))

    def test_output_options_belong_to_write(self):
        with self.assertRaises(hrad.OptionError) as e:
            hrad.solve("furnace", method="uniform", exposure=2.0)
        self.assertIn("Solution.write()", str(e.exception))
        sol = hrad.solve("furnace", method="uniform", elements_per_patch=1, quiet=True)
        with self.assertRaises(hrad.OptionError) as e:
            sol.write(tempfile.gettempdir(), oracle="f")
        self.assertIn("hrad.solve()", str(e.exception))


class Physics(unittest.TestCase):
    def exact_furnace(self, scene):
        (m,) = scene.materials
        rho, le = np.array(m["reflectance"]), np.array(m["emission"])
        return np.pi * le / (1 - rho)

    def test_furnace_closure(self):
        # A closed box of emitters: B = E / (1 - rho) everywhere (Nori's
        # furnace), exact up to the form factors' quadrature error (rows sum
        # to 1 within ~1e-4 at the default quadrature), amplified by the
        # interreflection rho / (1 - rho) = 1: 1e-3 leaves a margin.
        scene = hrad.load_scene("furnace")
        exact = self.exact_furnace(scene)
        for method in ("uniform", "hierarchical"):
            with self.subTest(method=method):
                sol = hrad.solve(scene, method=method, quiet=True)
                self.assertEqual(sol.method, method)
                b = sol.element_radiosity
                np.testing.assert_allclose(b, np.broadcast_to(exact, b.shape), rtol=1e-3)
                total = (sol.mesh.area[:, None] * sol.mesh.element_radiosity).sum(0)
                np.testing.assert_allclose(total, exact * scene.patch_area.sum(), rtol=1e-3)
        # Uniform vertex values average the element values around them.
        b = hrad.solve(scene, method="uniform", quiet=True).vertex_radiosity
        np.testing.assert_allclose(b, np.broadcast_to(exact, b.shape), rtol=1e-3)

    def test_link_form_factors_are_reciprocal(self):
        # A_r F_rs = A_s F_sr for every pair linked both ways that sees the
        # other fully; each form factor carries the relative error of the
        # adaptive quadrature (quadrature_tolerance), so the two sides differ
        # by at most twice that.
        tol = 1e-3
        sol = hrad.solve("cornell", method="hierarchical", quadrature_tolerance=tol, quiet=True)
        L = sol.links
        self.assertIsNotNone(L)
        for k in ("receiver", "source", "form_factor", "receiver_area", "source_area"):
            self.assertIn(k, L)
        seen = {}
        for i, (r, s) in enumerate(zip(L["receiver"], L["source"])):
            seen[(int(r), int(s))] = i
        pairs = [(i, seen[(s, r)]) for (r, s), i in seen.items()
                 if (s, r) in seen and r < s
                 and L["visibility"][i] == 1 and L["visibility"][seen[(s, r)]] == 1]
        self.assertGreater(len(pairs), 10)
        for i, j in pairs:
            a = L["receiver_area"][i] * L["form_factor"][i]
            b = L["receiver_area"][j] * L["form_factor"][j]
            self.assertAlmostEqual(L["receiver_area"][i], L["source_area"][j])
            self.assertLessEqual(abs(a - b), 2 * tol * max(a, b) + 1e-12, (i, j))

    def test_bounds_hold_the_solution(self):
        sol = hrad.solve("cornell", method="hierarchical", oracle="bounds", quiet=True)
        lo, hi = sol.bounds
        b = sol.mesh.element_radiosity
        self.assertEqual(lo.shape, b.shape)
        self.assertTrue(np.all(lo <= b + 1e-9 * np.abs(b)))
        self.assertTrue(np.all(b <= hi + 1e-9 * np.abs(b)))
        self.assertIsNone(hrad.solve("furnace", method="uniform", quiet=True).bounds)


class AgreesWithCli(Temp):
    def test_arrays_and_files_match_hrad_solve(self):
        args = {"method": "hierarchical-dm", "bf_epsilon": 0.01, "threads": 2}
        cli_args = ["--method", "hierarchical-dm", "--bf-epsilon", "0.01", "--threads", "2"]
        out_args = ["--resolution", "32x24", "--spp", "1"]
        cli_dir = os.path.join(self.dir, "cli")
        r = run_cli("solve", "cornell", *cli_args, *out_args, "-o", cli_dir)
        self.assertEqual(r.returncode, 0, r.stderr)

        sol = hrad.solve("cornell", quiet=True, **args)
        py_dir = sol.write(os.path.join(self.dir, "py"), resolution="32x24", spp=1)
        self.assertEqual(sorted(os.listdir(py_dir)), sorted(os.listdir(cli_dir)))

        for name, mesh in (("mesh.vtp", sol.mesh), ("dm_mesh.vtp", sol.display_mesh)):
            with self.subTest(file=name):
                for d in (cli_dir, py_dir):
                    pts, cells, points = read_vtp(os.path.join(d, name))
                    np.testing.assert_array_equal(pts, mesh.positions)
                    np.testing.assert_array_equal(cells["radiosity"], mesh.element_radiosity)
                    np.testing.assert_array_equal(points["radiosity"], mesh.vertex_radiosity)
                    np.testing.assert_array_equal(cells["patch_id"], mesh.patch)
        np.testing.assert_array_equal(sol.element_radiosity, sol.display_mesh.element_radiosity)
        _, links, _ = read_vtp(os.path.join(cli_dir, "links.vtp"))
        np.testing.assert_array_equal(links["form_factor"], sol.links["form_factor"])
        np.testing.assert_array_equal(links["receiver_id"], sol.links["receiver"])

        stats = []
        for d in (cli_dir, py_dir):
            with open(os.path.join(d, "stats.json")) as f:
                stats.append(json.load(f))
        for key in ("elements", "vertices", "rays_solve", "display_elements", "method"):
            self.assertEqual(stats[0][key], stats[1][key], key)
        self.assertEqual(stats[1]["rays_solve"], sol.rays)
        values = [{k: v["value"] for k, v in st["options"].items()
                   if k not in ("out", "quiet")} for st in stats]
        self.assertEqual(values[0], values[1])
        self.assertEqual(stats[1]["command"][:3], ["hrad", "solve", "cornell"])
        self.assertEqual(sol.stats["links"], stats[0]["links"])
        self.assertAlmostEqual(stats[1]["phases"]["solve"], sol.seconds)
        # The Python run wrote the same image.
        images = []
        for d in (cli_dir, py_dir):
            with open(os.path.join(d, "image.png"), "rb") as f:
                images.append(f.read())
        self.assertEqual(images[0], images[1])

    def test_triangles_cover_the_elements(self):
        sol = hrad.solve("cornell", method="uniform", elements_per_patch=4, quiet=True)
        tri = sol.triangles
        self.assertEqual(tri.shape[1], 3)
        p = sol.positions
        area = 0.5 * np.linalg.norm(np.cross(p[tri[:, 1]] - p[tri[:, 0]],
                                             p[tri[:, 2]] - p[tri[:, 0]]), axis=1)
        np.testing.assert_allclose(area.sum(), sol.mesh.area.sum(), rtol=1e-9)
        np.testing.assert_allclose(sol.mesh.area.sum(), hrad.load_scene("cornell").patch_area.sum(),
                                   rtol=1e-9)


class References(Temp):
    def test_furnace_points_within_their_errors(self):
        scene = hrad.load_scene("furnace")
        pts = hrad.sample_points(scene, per_patch=2)
        self.assertEqual(len(pts), 2 * len(scene))
        ref = hrad.reference(scene, pts, min_paths=2048, quiet=True)
        exact = Physics.exact_furnace(None, scene)
        self.assertEqual(ref.radiosity.shape, (12, 3))
        self.assertTrue(np.all(np.abs(ref.radiosity - exact) <= 5 * ref.standard_error + 1e-9))
        self.assertTrue(np.all(ref.paths >= 2048))

    def test_same_values_as_hrad_reference(self):
        pts_csv = os.path.join(self.dir, "pts.csv")
        out_csv = os.path.join(self.dir, "ref.csv")
        self.assertEqual(run_cli("sample-points", "cornell", "--per-patch", "1", "--out",
                                 pts_csv).returncode, 0)
        r = run_cli("reference", "cornell", "--points", pts_csv, "--out", out_csv,
                    "--min-paths", "64", "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        table = np.genfromtxt(out_csv, delimiter=",", names=True)
        pts = hrad.sample_points("cornell", per_patch=1)
        np.testing.assert_allclose(pts.positions,
                                   np.stack([table["x"], table["y"], table["z"]], 1), rtol=1e-9)
        ref = hrad.reference("cornell", np.hstack([pts.positions, pts.normals]), min_paths=64)
        # The CSV holds 9 significant digits.
        np.testing.assert_allclose(ref.radiosity,
                                   np.stack([table["B_r"], table["B_g"], table["B_b"]], 1),
                                   rtol=1e-8, atol=1e-12)

    def test_bad_points_and_options(self):
        with self.assertRaises(hrad.OptionError) as e:
            hrad.reference("furnace", [[0.5, 0.5, 0.5, 0, 0, 1]])
        self.assertIn("lies on no patch", str(e.exception))
        with self.assertRaises(hrad.OptionError) as e:
            hrad.reference("furnace", hrad.sample_points("furnace", 1), min_paths=0)
        self.assertEqual(str(e.exception), "--min-paths: must be > 0, not 0")
        with self.assertRaises(hrad.OptionError):
            hrad.reference("furnace", np.zeros((3, 4)))


class Interrupt(unittest.TestCase):
    def test_ctrl_c_raises_keyboard_interrupt(self):
        # A solve of minutes (about 6000 elements' form factors), stopped at
        # its next progress report after the signal: well inside the timeout.
        code = ("import hrad, sys\n"
                "s = hrad.load_scene('cornell')\n"
                "print('ready', flush=True)\n"
                "try:\n"
                "    hrad.solve(s, method='uniform', max_edge_relative=0.025, quiet=True)\n"
                "except KeyboardInterrupt:\n"
                "    print('interrupted', flush=True)\n"
                "    sys.exit(3)\n")
        p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ)
        self.assertEqual(p.stdout.readline().strip(), "ready")
        time.sleep(1.0)
        p.send_signal(signal.SIGINT)
        try:
            out, err = p.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            p.kill()
            p.communicate()
            self.fail("Ctrl-C did not stop the solve")
        self.assertEqual(p.returncode, 3, err)
        self.assertIn("interrupted", out)


class Notebook(unittest.TestCase):
    def test_notebook_holds_the_script(self):
        # CTest runs the script (python.notebook_example); the notebook's code
        # cells are the script's, so that neither rots.
        base = os.path.join(os.environ["HRAD_SOURCE"], "experiments", "notebooks",
                            "hierarchical_meshes")
        with open(base + ".py") as f:
            script = f.read()
        with open(base + ".ipynb") as f:
            cells = [c for c in json.load(f)["cells"] if c["cell_type"] == "code"]
        code = script.split('"""', 2)[2].split('\n\nif __name__ == "__main__":')[0].strip()
        self.assertEqual("\n\n\n".join("".join(c["source"]) for c in cells[1:-1]), code)
        self.assertEqual("".join(cells[-1]["source"]), "fig = main()")


if __name__ == "__main__":
    unittest.main()
