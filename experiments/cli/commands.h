// The subcommands of the `hrad` executable and what they share: the method
// options, the [options] table of scene files, the method dispatch.
#pragma once

#include <hrad/core/progress.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/core/vtk_io.h>
#include <hrad/evaluation/csv.h>
#include <hrad/hierarchy/hierarchical_dm.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/solvers/path_reference.h>

#include "method_options.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrad::cli {

/// How scene files are read (--mgf-divisions), for every subcommand that
/// loads a scene.
void addSceneLoadOptions(CLI::App& app, SceneLoadOptions& o);

/// The options of the path-traced point reference (`hrad reference`):
/// --min-paths, --max-paths, --target-error, --seed.
void addPathReferenceOptions(CLI::App& app, PathReferenceOptions& o);

/// Apply a scene file's [options] table to the options of `app` that the
/// command line did not give (count() == 0). Unknown keys and bad values are
/// input errors of the scene file. Returns the names applied.
std::vector<std::string> applySceneOptions(CLI::App& app, const SceneSource& src,
                                           const std::string& sceneArg);

/// Every option of `app` with its value and where it came from
/// ("command line", "scene file" or "default"), for stats.json. The value of
/// a declared field is taken from `values` (fieldValues of its options struct).
nlohmann::json parametersJson(const CLI::App& app, const std::vector<std::string>& fromScene,
                              const nlohmann::json& values);
/// The values of every method and run option by long name.
nlohmann::json optionValues(MethodOptions& method, RunOptions& run);

/// Progress of phases longer than 2 s on stderr (core/progress.h: a bar on a
/// terminal, log lines otherwise; silent under --quiet).
ProgressCallback logProgress();

/// A snapshot of a running method for a .pvd series: the shot count
/// (progressive) or the pass (adaptive, hierarchical). The same type as
/// hrad::SnapshotCallback of solvers/uniform_method.h.
using Snapshot = std::function<void(const MeshSolution& snapshot, std::uint64_t step)>;

struct MethodResult {
    MeshSolution solution;          ///< mesh.vtp
    std::optional<PolyData> links;  ///< links.vtp, for the hierarchical methods
    /// The mesh that images and errors are taken from when it is not
    /// `solution` (hierarchical-dm: the display mesh, dm_mesh.vtp).
    std::optional<MeshSolution> display;
    /// Further files of the method (discontinuities.vtp), by file name.
    std::vector<std::pair<std::string, PolyData>> extraFiles;

    MeshSolution& evaluated() { return display ? *display : solution; }
};

/// One method as `hrad` runs it: the library call behind `--method NAME`,
/// with the options mapped onto the library's. `snapshot`, when set, sees the
/// solution every --pvd-every steps (shots or passes).
using MethodRunner = MethodResult (*)(const MethodOptions& o, const Scene& scene,
                                      const Visibility& vis, const Snapshot& snapshot,
                                      const ProgressCallback& progress);
struct Method {
    std::string name;  ///< the --method name
    MethodRunner run;
};
/// Every method, in the order --help lists them (method_registry.cpp).
const std::vector<Method>& methods();
/// The method called `name`, or nullptr.
const Method* findMethod(const std::string& name);

/// Run one method end to end by its name o.method; Error for an unknown name.
MethodResult runMethod(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                       const Snapshot& snapshot, const ProgressCallback& progress);

/// A method's result with what `hrad solve` records of its solve.
struct SolvedMethod {
    MethodResult result;
    std::uint64_t rays = 0;  ///< shadow rays cast by the solve
    double seconds = 0.0;    ///< wall time of the solve
    nlohmann::json options;  ///< every option with its value and source, as in stats.json
};

/// How a program other than `hrad` drives `hrad solve` (the Python module,
/// experiments/python/): it may hand in the loaded scene and a progress
/// callback, and either stop after the solve or have a solve written.
struct SolveHooks {
    const SceneSource* source = nullptr;  ///< the scene, instead of loading the scene argument
    ProgressCallback progress;            ///< instead of logProgress()
    /// Called with the solve instead of writing the output folder.
    std::function<void(SolvedMethod&&)> onSolved;
    /// Written into the output folder instead of running the method.
    const SolvedMethod* solved = nullptr;
};

/// A bad command line: the message main() prints for it.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// `hrad solve ARGS` as main() runs it (`args` without "hrad solve"), with
/// `hooks`. A bad argument throws UsageError; a bad input hrad::Error.
int runSolveCommand(std::vector<std::string> args, const SolveHooks& hooks);

/// main()'s line for an unknown option among the arguments `app` left over
/// ("hrad solve: unknown option --x (did you mean --y?)"); "" when no
/// option is close to one of them.
std::string unknownOptionMessage(const CLI::App& app);

/// First number found under any of `keys`, searched depth-first through
/// nested objects of `j`; NaN if none.
double findNumber(const nlohmann::json& j, const std::vector<std::string>& keys);

/// The command line as given (for stats.json); set once by main().
const std::vector<std::string>& commandLine();
void setCommandLine(int argc, char** argv);
void setCommandLine(std::vector<std::string> args);

/// Subcommand registration: each adds itself to `app` and returns the action
/// to run when it was selected.
struct Command {
    CLI::App* app = nullptr;
    std::function<int()> run;
};
Command addSolveCommand(CLI::App& app);
Command addInfoCommand(CLI::App& app);
Command addCompareCommand(CLI::App& app);
Command addReferenceCommand(CLI::App& app);

Command addSamplePointsCommand(CLI::App& app);
Command addImageErrorCommand(CLI::App& app);
Command addConvertCommand(CLI::App& app);

}  // namespace hrad::cli
