// The subcommands of the `hrad` executable and what they share: the method
// options on the command line, the [options] table of scene files.
#pragma once

#include <hrad/core/progress.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/core/vtk_io.h>
#include <hrad/evaluation/csv.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/methods/hierarchical_dm.h>
#include <hrad/methods/method.h>
#include <hrad/methods/method_options.h>
#include <hrad/solvers/path_reference.h>

#include "option_fields.h"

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

// The methods and their options live in hrad::methods (experiments/methods);
// the CLI parses and prints them.
using methods::findMethod;
using methods::Method;
using methods::methodNames;
using methods::MethodOptions;
using methods::MethodResult;
using methods::runMethod;
using methods::RunOptions;
using methods::Snapshot;

/// Declare the method options on a subcommand (groups "Method", "Mesh", ...).
void addMethodOptions(CLI::App& app, MethodOptions& o);
/// Declare the run options (--threads, -q) on a subcommand.
void addRunOptions(CLI::App& app, RunOptions& o);

/// How scene files are read (--mgf-divisions), for every subcommand that
/// loads a scene.
void addSceneLoadOptions(CLI::App& app, SceneLoadOptions& o);

/// The options of the path-traced point reference (`hrad reference`):
/// --min-paths, --max-paths, --target-error, --seed.
void addPathReferenceOptions(CLI::App& app, solvers::PathReferenceOptions& o);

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
