// The compiled part of the Python module `hrad` (hrad/__init__.py is the
// part users read): scenes, `hrad solve` through its own option parsing and
// output stage (commands.h, SolveHooks), the path-traced point reference.
// Long calls run on a worker thread with the GIL released; Ctrl-C stops a
// method at its next progress report and raises KeyboardInterrupt.
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/solvers/path_reference.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace py = pybind11;

namespace hrad::python {
using namespace hrad::solvers;

namespace {

using cli::SolvedMethod;

/// Run `work` on a worker thread while the caller waits without the GIL,
/// looking for signals every 100 ms. On Ctrl-C, `cancel` is set (the work
/// stops at its next check) and KeyboardInterrupt is raised once it ended.
void runWithoutGil(const std::function<void()>& work, std::atomic<bool>* cancel) {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::exception_ptr error;
    std::thread worker([&] {
        try {
            work();
        } catch (...) {
            error = std::current_exception();
        }
        std::lock_guard lock(m);
        done = true;
        cv.notify_one();
    });
    bool interrupted = false;
    for (;;) {
        {
            py::gil_scoped_release release;
            std::unique_lock lock(m);
            if (cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return done; })) break;
        }
        if (!interrupted && PyErr_CheckSignals() != 0) {
            interrupted = true;
            if (cancel) cancel->store(true);
        }
    }
    worker.join();
    if (interrupted) throw py::error_already_set();
    if (error) std::rethrow_exception(error);
}

/// A callback that ends a method with an Error once `cancel` is set, then
/// shows progress as the command line does.
ProgressCallback cancellable(std::atomic<bool>& cancel) {
    return [&cancel, show = cli::logProgress()](const Progress& p) {
        // Never from the final report: it may come from a destructor.
        if (!p.finished && cancel.load()) throw Error("interrupted");
        show(p);
    };
}

py::array_t<double> colors(const std::vector<Color>& c) {
    py::array_t<double> a({py::ssize_t(c.size()), py::ssize_t(3)});
    auto v = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < c.size(); ++i)
        for (int k = 0; k < 3; ++k) v(py::ssize_t(i), k) = c[i][k];
    return a;
}

template <class T, class U>
py::array_t<T> vector1(const std::vector<U>& x) {
    py::array_t<T> a(py::ssize_t(x.size()));
    std::copy(x.begin(), x.end(), a.mutable_data());
    return a;
}

py::array_t<double> dataArray(const DataArray& d) {
    const py::ssize_t n = py::ssize_t(d.values.size()) / d.components;
    if (d.components == 1) return vector1<double>(d.values);
    py::array_t<double> a({n, py::ssize_t(d.components)});
    std::copy(d.values.begin(), d.values.end(), a.mutable_data());
    return a;
}

py::object fromJson(const nlohmann::json& j) {
    return py::module_::import("json").attr("loads")(j.dump());
}

/// A loaded scene (SceneSource) and the name it was loaded by.
struct PyScene {
    std::string source;
    SceneLoadOptions load;
    std::shared_ptr<const SceneSource> scene;
    const Scene& s() const { return scene->scene; }
};

void parseArgs(CLI::App& app, std::vector<std::string> args);

PyScene loadScene(const std::string& source, const std::vector<std::string>& args) {
    CLI::App app{"", "hrad"};
    SceneLoadOptions load;
    cli::addSceneLoadOptions(app, load);
    parseArgs(app, args);
    auto src = std::make_shared<SceneSource>(loadSceneSource(source, load));
    return {source, load, std::move(src)};
}

/// One mesh of a solution (mesh.vtp or dm_mesh.vtp) as numpy arrays.
struct PyMesh {
    std::shared_ptr<const SolvedMethod> owner;
    const MeshSolution* m = nullptr;

    py::array_t<double> positions() const {
        py::array_t<double> a({py::ssize_t(m->vertices.size()), py::ssize_t(3)});
        auto v = a.mutable_unchecked<2>();
        for (std::size_t i = 0; i < m->vertices.size(); ++i)
            for (int k = 0; k < 3; ++k) v(py::ssize_t(i), k) = m->vertices[i][k];
        return a;
    }
    /// Triangles fanned from each element's first corner (elements are convex).
    std::pair<py::array_t<std::uint32_t>, py::array_t<std::int64_t>> triangles() const {
        std::vector<std::uint32_t> tri;
        std::vector<std::int64_t> owner;
        for (std::size_t e = 0; e < m->size(); ++e)
            for (std::uint32_t c = m->cornerOffset[e] + 1; c + 1 < m->cornerOffset[e + 1]; ++c) {
                tri.insert(tri.end(),
                           {m->corners[m->cornerOffset[e]], m->corners[c], m->corners[c + 1]});
                owner.push_back(std::int64_t(e));
            }
        py::array_t<std::uint32_t> t({py::ssize_t(owner.size()), py::ssize_t(3)});
        std::copy(tri.begin(), tri.end(), t.mutable_data());
        return {t, vector1<std::int64_t>(owner)};
    }
    py::dict cellArrays() const {
        py::dict d;
        for (const DataArray& a : m->extraCellData) d[py::str(a.name)] = dataArray(a);
        return d;
    }
    py::object cellArray(const std::string& name) const {
        for (const DataArray& a : m->extraCellData)
            if (a.name == name) return dataArray(a);
        return py::none();
    }
};

/// A finished solve: the result, the scene and the arguments it ran with.
struct PySolution {
    PyScene scene;
    std::vector<std::string> args;  ///< `hrad solve` arguments after the scene
    std::shared_ptr<const SolvedMethod> solved;

    PyMesh mesh() const { return {solved, &solved->result.solution}; }
    py::object display() const {
        if (!solved->result.display) return py::none();
        return py::cast(PyMesh{solved, &*solved->result.display});
    }
    py::object links() const {
        if (!solved->result.links) return py::none();
        py::dict d;
        for (const DataArray& a : solved->result.links->cellData) {
            if (a.name == "receiver_id" || a.name == "source_id") {
                const std::string key = a.name == "receiver_id" ? "receiver" : "source";
                d[py::str(key)] = vector1<std::int64_t>(a.values);
            } else {
                d[py::str(a.name)] = dataArray(a);
            }
        }
        return d;
    }
};

std::vector<std::string> withScene(const PyScene& scene, const std::vector<std::string>& args) {
    std::vector<std::string> all{scene.source};
    if (scene.load.mgfDivisions)
        all.push_back(fmt::format("--mgf-divisions={}", *scene.load.mgfDivisions));
    all.insert(all.end(), args.begin(), args.end());
    return all;
}

void setCommand(const std::vector<std::string>& args) {
    std::vector<std::string> cmd{"hrad", "solve"};
    cmd.insert(cmd.end(), args.begin(), args.end());
    cli::setCommandLine(std::move(cmd));
}

PySolution solve(const PyScene& scene, const std::vector<std::string>& args) {
    std::atomic<bool> cancel{false};
    cli::SolveHooks hooks;
    hooks.source = scene.scene.get();
    hooks.progress = cancellable(cancel);
    std::shared_ptr<SolvedMethod> solved;
    hooks.onSolved = [&](SolvedMethod&& s) {
        solved = std::make_shared<SolvedMethod>(std::move(s));
    };
    const std::vector<std::string> all = withScene(scene, args);
    setCommand(all);
    runWithoutGil([&] { cli::runSolveCommand(all, hooks); }, &cancel);
    if (!solved) throw Error("hrad solve ended before the method ran");
    return {scene, args, std::move(solved)};
}

void writeSolution(const PySolution& sol, const std::string& dir,
                   const std::vector<std::string>& args) {
    std::atomic<bool> cancel{false};
    cli::SolveHooks hooks;
    hooks.source = sol.scene.scene.get();
    hooks.progress = cancellable(cancel);
    hooks.solved = sol.solved.get();
    std::vector<std::string> all = withScene(sol.scene, sol.args);
    all.insert(all.end(), args.begin(), args.end());
    all.insert(all.end(), {"--out", dir});
    setCommand(all);
    runWithoutGil([&] { cli::runSolveCommand(all, hooks); }, &cancel);
}

/// Parse `args` for `app` as the command line does; UsageError with its message.
void parseArgs(CLI::App& app, std::vector<std::string> args) {
    std::reverse(args.begin(), args.end());
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        const std::string unknown = cli::unknownOptionMessage(app);
        throw cli::UsageError(unknown.empty() ? e.what() : unknown);
    }
}

/// The option names of the method (MethodOptions) and run (RunOptions, quiet).
std::vector<std::string> methodOptionNames() {
    cli::MethodOptions m;
    cli::RunOptions r;
    std::vector<std::string> names = hrad::fieldNames(m);
    for (const std::string& n : hrad::fieldNames(r)) names.push_back(n);
    names.push_back("quiet");
    return names;
}

/// Every long option of `hrad solve`.
std::vector<std::string> solveOptionNames() {
    CLI::App app{"", "hrad"};
    cli::Command c = cli::addSolveCommand(app);
    std::vector<std::string> names;
    for (const CLI::Option* o : c.app->get_options()) {
        if (!o->nonpositional()) continue;
        const std::string n = o->get_single_name();
        if (!n.empty() && n.rfind("help", 0) != 0 && n.size() > 1) names.push_back(n);
    }
    return names;
}

struct PyReference {
    py::array_t<double> radiosity, standardError;
    py::array_t<std::int64_t> paths;
};

PyReference reference(const PyScene& scene, py::array_t<double, py::array::c_style> positions,
                      py::array_t<double, py::array::c_style> normals,
                      py::array_t<std::int64_t, py::array::c_style> patches,
                      const std::vector<std::string>& args) {
    CLI::App app{"", "reference"};
    PathReferenceOptions opts;
    cli::RunOptions run;
    cli::addPathReferenceOptions(app, opts);
    cli::addRunOptions(app, run);
    parseArgs(app, args);
    if (positions.ndim() != 2 || positions.shape(1) != 3 || normals.ndim() != 2 ||
        normals.shape(1) != 3 || normals.shape(0) != positions.shape(0) || patches.ndim() != 1 ||
        patches.shape(0) != positions.shape(0))
        throw cli::UsageError("points: positions and normals are (N, 3) arrays, patches (N,)");
    const Scene& s = scene.s();
    std::vector<SurfacePoint> pts(std::size_t(positions.shape(0)));
    auto p = positions.unchecked<2>();
    auto n = normals.unchecked<2>();
    auto id = patches.unchecked<1>();
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const auto r = py::ssize_t(i);
        pts[i].position = Vec3(p(r, 0), p(r, 1), p(r, 2));
        pts[i].normal = Vec3(n(r, 0), n(r, 1), n(r, 2));
        const std::int64_t given = id(r);
        if (given >= std::int64_t(s.patches.size()) || given < -1)
            throw cli::UsageError(fmt::format("point {}: patch {} of a scene of {} patches", i,
                                              given, s.patches.size()));
        pts[i].patch = given >= 0 ? int(given) : findPatch(s, pts[i].position, pts[i].normal);
        if (pts[i].patch < 0)
            throw cli::UsageError(
                fmt::format("point {} at ({:.6g}, {:.6g}, {:.6g}) lies on no patch of {}", i,
                            pts[i].position.x, pts[i].position.y, pts[i].position.z, scene.source));
    }
    setQuiet(run.quiet);
    std::vector<PointEstimate> est;
    runWithoutGil(
        [&] {
            const int threads = cli::capThreads(run.threads, "threads");
            std::optional<tbb::global_control> gc;
            if (threads > 0)
                gc.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
            const Visibility vis(s);
            est = pathTraceRadiosity(s, vis, pts, opts);
        },
        nullptr);
    std::vector<Color> b, se;
    std::vector<std::int64_t> paths;
    for (const PointEstimate& e : est) {
        b.push_back(e.radiosity);
        se.push_back(e.standardError);
        paths.push_back(e.paths);
    }
    return {colors(b), colors(se), vector1<std::int64_t>(paths)};
}

py::tuple samplePoints(const PyScene& scene, int perPatch, std::uint64_t seed) {
    if (perPatch < 1)
        throw cli::UsageError(fmt::format("--per-patch: must be > 0, not {}", perPatch));
    const std::vector<SurfacePoint> pts = samplePatchPoints(scene.s(), perPatch, seed);
    std::vector<Color> pos, nor;
    std::vector<std::int64_t> patch;
    for (const SurfacePoint& p : pts) {
        pos.push_back(p.position);
        nor.push_back(p.normal);
        patch.push_back(p.patch);
    }
    return py::make_tuple(colors(pos), colors(nor), vector1<std::int64_t>(patch));
}

}  // namespace

}  // namespace hrad::python

PYBIND11_MODULE(_hrad, m) {
    using namespace hrad;
    using namespace hrad::python;
    m.doc() = "hrad's compiled core; use the package `hrad`.";
    m.attr("__version__") = HRAD_VERSION;

    static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
    static py::exception<InputError> inputError(m, "InputError", error.ptr());
    static py::exception<cli::UsageError> optionError(m, "OptionError", PyExc_ValueError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const InputError& e) {
            PyErr_SetString(inputError.ptr(), e.what());
        } catch (const Error& e) {
            PyErr_SetString(error.ptr(), e.what());
        } catch (const cli::UsageError& e) {
            PyErr_SetString(optionError.ptr(), e.what());
        }
    });

    py::class_<PyScene>(m, "Scene")
        .def_readonly("source", &PyScene::source)
        .def_property_readonly("patch_count", [](const PyScene& s) { return s.s().patches.size(); })
        .def("__len__", [](const PyScene& s) { return s.s().patches.size(); })
        .def_property_readonly("bounds",
                               [](const PyScene& s) {
                                   const Bounds3 b = s.s().bounds();
                                   return colors({b.lo, b.hi});
                               })
        .def_property_readonly("diameter", [](const PyScene& s) { return s.s().diameter(); })
        .def_property_readonly("materials",
                               [](const PyScene& s) {
                                   py::list l;
                                   for (const Material& mt : s.s().materials) {
                                       py::dict d;
                                       d["name"] = mt.name;
                                       d["reflectance"] = std::vector<double>{
                                           mt.reflectance.x, mt.reflectance.y, mt.reflectance.z};
                                       d["emission"] = std::vector<double>{
                                           mt.emission.x, mt.emission.y, mt.emission.z};
                                       d["two_sided"] = mt.twoSided;
                                       l.append(d);
                                   }
                                   return l;
                               })
        .def_property_readonly("patch_material",
                               [](const PyScene& s) {
                                   std::vector<std::int64_t> v;
                                   for (const Patch& p : s.s().patches) v.push_back(p.material);
                                   return vector1<std::int64_t>(v);
                               })
        .def_property_readonly("patch_area",
                               [](const PyScene& s) {
                                   std::vector<double> v;
                                   for (const Patch& p : s.s().patches) v.push_back(p.area);
                                   return vector1<double>(v);
                               })
        .def_property_readonly("patch_normal",
                               [](const PyScene& s) {
                                   std::vector<Color> v;
                                   for (const Patch& p : s.s().patches) v.push_back(p.normal());
                                   return colors(v);
                               })
        .def_property_readonly("patch_centroid",
                               [](const PyScene& s) {
                                   std::vector<Color> v;
                                   for (const Patch& p : s.s().patches) v.push_back(p.centroid);
                                   return colors(v);
                               })
        .def("patch_vertices",
             [](const PyScene& s, std::size_t i) {
                 if (i >= s.s().patches.size()) throw py::index_error("no such patch");
                 return colors(s.s().patches[i].vertices);
             })
        .def_property_readonly("emitted_power",
                               [](const PyScene& s) { return colors({s.s().emittedPower()})[0]; })
        .def_property_readonly("warnings", [](const PyScene& s) { return s.s().warnings; })
        .def_property_readonly("files", [](const PyScene& s) { return s.s().files; })
        .def_property_readonly("options", [](const PyScene& s) { return s.scene->options; });

    py::class_<PyMesh>(m, "Mesh")
        .def_property_readonly("positions", &PyMesh::positions)
        .def_property_readonly("element_radiosity",
                               [](const PyMesh& x) { return colors(x.m->radiosity); })
        .def_property_readonly("vertex_radiosity",
                               [](const PyMesh& x) { return colors(x.m->vertexRadiosity); })
        .def_property_readonly(
            "corner_offsets",
            [](const PyMesh& x) { return vector1<std::uint32_t>(x.m->cornerOffset); })
        .def_property_readonly("corners",
                               [](const PyMesh& x) { return vector1<std::uint32_t>(x.m->corners); })
        .def("_triangles", &PyMesh::triangles)
        .def_property_readonly("patch",
                               [](const PyMesh& x) { return vector1<std::int64_t>(x.m->patch); })
        .def_property_readonly("level",
                               [](const PyMesh& x) { return vector1<std::int64_t>(x.m->level); })
        .def_property_readonly("area", [](const PyMesh& x) { return vector1<double>(x.m->area); })
        .def_property_readonly("cell_arrays", &PyMesh::cellArrays)
        .def("cell_array", &PyMesh::cellArray)
        .def("__len__", [](const PyMesh& x) { return x.m->size(); });

    py::class_<PySolution>(m, "Solution")
        .def_readonly("scene", &PySolution::scene)
        .def_readonly("args", &PySolution::args)
        .def_property_readonly("mesh", &PySolution::mesh)
        .def_property_readonly("display_mesh", &PySolution::display)
        .def_property_readonly("links", &PySolution::links)
        .def_property_readonly("method",
                               [](const PySolution& s) { return s.solved->result.solution.method; })
        .def_property_readonly("method_stats",
                               [](const PySolution& s) {
                                   const cli::MethodResult& r = s.solved->result;
                                   return fromJson(r.display ? r.display->stats : r.solution.stats);
                               })
        .def_property_readonly("options",
                               [](const PySolution& s) { return fromJson(s.solved->options); })
        .def_property_readonly("rays", [](const PySolution& s) { return s.solved->rays; })
        .def_property_readonly("seconds", [](const PySolution& s) { return s.solved->seconds; });

    py::class_<PyReference>(m, "Reference")
        .def_readonly("radiosity", &PyReference::radiosity)
        .def_readonly("standard_error", &PyReference::standardError)
        .def_readonly("paths", &PyReference::paths);

    m.def("load_scene", &loadScene, py::arg("source"), py::arg("args"));
    m.def("solve", &solve, py::arg("scene"), py::arg("args"));
    m.def("write", &writeSolution, py::arg("solution"), py::arg("dir"), py::arg("args"));
    m.def("reference", &reference, py::arg("scene"), py::arg("positions"), py::arg("normals"),
          py::arg("patches"), py::arg("args"));
    m.def("sample_points", &samplePoints, py::arg("scene"), py::arg("per_patch"), py::arg("seed"));
    m.def("method_names", [] { return cli::methodNames(); });
    m.def("method_option_names", &methodOptionNames);
    m.def("solve_option_names", &solveOptionNames);
    m.def("options_markdown", [] {
        return hrad::fieldsMarkdown(cli::MethodOptions{}) + hrad::fieldsMarkdown(cli::RunOptions{});
    });
}
