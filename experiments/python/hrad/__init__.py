"""hrad from Python: load a scene, solve it with any method of `hrad solve`,
read the result as numpy arrays, write the same output folder as the command
line, and compute the path-traced point reference.

    import hrad
    scene = hrad.load_scene("cornell")          # built-in name, .obj, .mgf, .toml
    sol = hrad.solve(scene, method="hierarchical", bf_epsilon=1e-3)
    sol.element_radiosity                       # (E, 3) exitance per element
    sol.write("out/cornell")                    # = hrad solve cornell ... -o out/cornell

Options are those of `hrad solve` by their long names, with "_" for "-"
(`max_edge_relative=0.05`, `final_gather=False`); defaults, ranges and error
messages are the command line's, and a scene file's [options] table applies
as it does there. `hrad.method_names()` and `hrad.option_names()` list them;
`hrad solve --help` documents them.
"""

import os as _os

import numpy as _np

from . import _hrad
from ._hrad import Error, InputError, OptionError, Mesh, Scene

__version__ = _hrad.__version__

__all__ = [
    "Error",
    "InputError",
    "OptionError",
    "Mesh",
    "Scene",
    "Solution",
    "Points",
    "Reference",
    "load_scene",
    "solve",
    "reference",
    "sample_points",
    "method_names",
    "option_names",
]

_METHOD_OPTIONS = frozenset(_hrad.method_option_names())
_SOLVE_OPTIONS = frozenset(_hrad.solve_option_names())


def method_names():
    """The methods of `hrad solve --method`, in the order of its --help."""
    return list(_hrad.method_names())


def option_names():
    """The options `solve` takes (method and run options), by long name."""
    return sorted(_METHOD_OPTIONS)


def _arguments(options):
    """Keyword options as command-line arguments ("--name=value")."""
    args = []
    for key, value in options.items():
        if value is None:
            continue  # the default
        name = key.replace("_", "-")
        if isinstance(value, (bool, _np.bool_)):
            text = "true" if value else "false"
        elif isinstance(value, float):
            text = repr(value)
        elif isinstance(value, _os.PathLike):
            text = _os.fspath(value)
        else:
            text = str(value)
        args.append(f"--{name}={text}")
    return args


def _check_names(options, allowed, where, elsewhere):
    """An option of `hrad solve` that belongs to another call: say which."""
    for key in options:
        name = key.replace("_", "-")
        if name in allowed or name not in _SOLVE_OPTIONS:
            continue  # unknown names are left to the command line's parser
        if name == "mgf-divisions":
            elsewhere = "hrad.load_scene()"
        elif name == "out":
            elsewhere = "Solution.write()'s directory"
        raise OptionError(f"--{name} is an option of {elsewhere}, not of {where}")


def load_scene(source, mgf_divisions=None):
    """The scene `source`: a built-in name ("cornell", "furnace"), an .obj or
    .mgf file, or a .toml scene file (whose [options] become the defaults of
    `solve`). `mgf_divisions`: divisions per quarter circle of MGF curved
    primitives (as `hrad solve --mgf-divisions`)."""
    if isinstance(source, Scene):
        return source
    return _hrad.load_scene(_os.fspath(source), _arguments({"mgf_divisions": mgf_divisions}))


def _scene(scene):
    return scene if isinstance(scene, Scene) else load_scene(scene)


class Solution:
    """The result of `solve`.

    mesh          the leaf elements (mesh.vtp of `hrad solve`)
    display_mesh  hierarchical-dm's display mesh (dm_mesh.vtp), else None
    element_radiosity, vertex_radiosity, positions, triangles
                  of the mesh images and reference errors are taken from:
                  the display mesh where there is one, else the leaves
    bounds        (lower, upper) radiosity per leaf where the method solved
                  for bounds (oracle "bounds" or solve_bounds=True), else None
    links         the hierarchical methods' links as arrays: receiver and
                  source (element ids, as mesh.cell_array("element_id")),
                  form_factor, visibility, transport, receiver_level,
                  source_level, receiver_area, source_area; else None
    stats         the method's statistics (stats.json without the run's)
    options       every option with its value and source, as stats.json's
    """

    def __init__(self, core):
        self._core = core

    scene = property(lambda self: self._core.scene)
    method = property(lambda self: self._core.method)
    mesh = property(lambda self: self._core.mesh)
    display_mesh = property(lambda self: self._core.display_mesh)
    options = property(lambda self: self._core.options)
    rays = property(lambda self: self._core.rays, doc="shadow rays cast by the solve")
    seconds = property(lambda self: self._core.seconds, doc="wall time of the solve")

    @property
    def stats(self):
        return self._core.method_stats

    @property
    def links(self):
        return self._core.links

    @property
    def evaluated_mesh(self):
        return self.display_mesh if self.display_mesh is not None else self.mesh

    @property
    def element_radiosity(self):
        return self.evaluated_mesh.element_radiosity

    @property
    def vertex_radiosity(self):
        return self.evaluated_mesh.vertex_radiosity

    @property
    def positions(self):
        return self.evaluated_mesh.positions

    @property
    def triangles(self):
        return triangles(self.evaluated_mesh)[0]

    @property
    def bounds(self):
        lo = self.mesh.cell_array("radiosity_lower")
        hi = self.mesh.cell_array("radiosity_upper")
        return None if lo is None else (lo, hi)

    def write(self, directory, **output_options):
        """Write the output folder of `hrad solve -o DIRECTORY` for this
        solution (mesh.vtp, images, stats.json, ...), atomically. Output
        options are `hrad solve`'s (render="flat", resolution="256x256",
        exposure=0.5, reference="uniform:8", ...). Returns the folder."""
        _check_names(output_options, _SOLVE_OPTIONS - _METHOD_OPTIONS - {"mgf-divisions", "out"},
                     "Solution.write()",
                     "hrad.solve()")
        directory = _os.fspath(directory)
        _hrad.write(self._core, directory, _arguments(output_options))
        return directory

    def __repr__(self):
        return (f"<hrad.Solution {self.method} on {self.scene.source}: "
                f"{len(self.mesh)} elements>")


def triangles(mesh):
    """(triangles (T, 3) into mesh.positions, element (T,) of each): the
    mesh's convex elements fanned from their first corner."""
    return mesh._triangles()


def solve(scene, method=None, **options):
    """Solve `scene` (a Scene or what load_scene takes) with `method` and the
    options of `hrad solve` by long name ("_" or "-"). An option left out (or
    None) takes the scene file's [options] value, else the command line's
    default (method: "hierarchical-dm"). Runs without the GIL;
    Ctrl-C stops the method and raises KeyboardInterrupt. Bad option names or
    values raise OptionError with the command line's message."""
    _check_names(options, _METHOD_OPTIONS, "hrad.solve()", "Solution.write()")
    return Solution(_hrad.solve(_scene(scene), _arguments({"method": method, **options})))


class Points:
    """Surface points: positions (N, 3), normals (N, 3), patches (N,) (-1:
    found from position and normal)."""

    def __init__(self, positions, normals, patches=None):
        self.positions = _np.ascontiguousarray(positions, dtype=_np.float64)
        self.normals = _np.ascontiguousarray(normals, dtype=_np.float64)
        if patches is None:
            patches = _np.full(len(self.positions), -1)
        self.patches = _np.ascontiguousarray(patches, dtype=_np.int64)

    def __len__(self):
        return len(self.positions)


Reference = _hrad.Reference


def sample_points(scene, per_patch=16, seed=1):
    """Reproducible stratified points on every patch: `hrad sample-points`,
    whose defaults (16 per patch, seed 1) are the reference points of
    `hrad solve --reference METHOD:...`."""
    return Points(*_hrad.sample_points(_scene(scene), int(per_patch), int(seed)))


def reference(scene, points, **options):
    """Radiosity at `points` by Monte Carlo path tracing, as `hrad reference`:
    options min_paths, max_paths, target_error, seed, threads. `points` is a
    Points or an (N, 6) array of x, y, z, nx, ny, nz. Returns a Reference
    with radiosity (N, 3), standard_error (N, 3) and paths (N,)."""
    if not isinstance(points, Points):
        a = _np.asarray(points, dtype=_np.float64)
        if a.ndim != 2 or a.shape[1] != 6:
            raise OptionError(f"points: an (N, 6) array of x,y,z,nx,ny,nz, not shape {a.shape}")
        points = Points(a[:, :3], a[:, 3:])
    return _hrad.reference(_scene(scene), points.positions, points.normals, points.patches,
                           _arguments(options))
