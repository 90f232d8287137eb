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

#include "option_fields.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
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

/// First number found under any of `keys`, searched depth-first through
/// nested objects of `j`; NaN if none.
double findNumber(const nlohmann::json& j, const std::vector<std::string>& keys);

/// The command line as given (for stats.json); set once by main().
const std::vector<std::string>& commandLine();
void setCommandLine(int argc, char** argv);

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
