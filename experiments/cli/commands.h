// The subcommands of the `hrad` executable and what they share: the method
// options, the [options] table of scene files, the method dispatch.
#pragma once

#include <hrad/core/scene_file.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/core/vtk_io.h>
// The CLI also includes solvers/adaptive.h, whose PassCallback the hierarchy's
// old alias would clash with.
#ifndef HRAD_NO_HIERARCHY_PASS_CALLBACK_ALIAS
#define HRAD_NO_HIERARCHY_PASS_CALLBACK_ALIAS
#endif
#include <hrad/core/progress.h>
#include <hrad/hierarchy/hierarchical_dm.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hrad::cli {

/// The hierarchical method's defaults, which the hierarchical options below
/// take so that the command line cannot drift from the library.
inline const HierarchicalOptions kHierarchicalDefaults{};
/// The defaults of the discontinuity-meshing options of `hierarchical-dm`.
inline const HierarchicalDMOptions kDMDefaults{};

/// Every option that selects or tunes a method. Defaults are documented where
/// the options are declared (addMethodOptions) and shown by `--help`.
struct MethodOptions {
    std::string method = "hierarchical-dm";

    int elementsPerPatch = 0;  ///< 0: the method's default (16; adaptive coarse mesh 4)
    double maxEdge = 0.0;
    double maxEdgeRelative = 0.0;

    std::string formFactor = "quadrature";
    int quadratureOrder = 3;
    int shadowRays = 16;
    int hemicubeResolution = 64;
    double memoryLimitGiB = 8.0;

    std::string solver = "gauss-seidel";
    double tolerance = 0.0;  ///< 0: the method's default
    int maxIterations = 1000;
    std::size_t directLimit = 6000;

    std::uint64_t maxShots = 100000;
    bool noAmbient = false;

    int initialLevels = 1;
    int maxLevels = 5;
    double threshold = 0.1;
    double minEdgeRelative = 0.0;
    std::size_t maxElements = 4000;
    int maxPasses = 0;  ///< 0: the method's default (adaptive 8, hierarchical: HierarchicalOptions)

    std::string oracle{toString(kHierarchicalDefaults.oracle)};
    std::string boundVariant{toString(kHierarchicalDefaults.bounds)};
    double fEpsilon = kHierarchicalDefaults.fEpsilon;
    double bfEpsilon = kHierarchicalDefaults.bfEpsilon;
    double boundsEpsilon = kHierarchicalDefaults.boundsEpsilon;
    bool oracleUpperBound = kHierarchicalDefaults.oracleUsesUpperBound;
    double minAreaRelative = kHierarchicalDefaults.minAreaRelative;
    bool noShaftCulling = !kHierarchicalDefaults.shaftCulling;
    int quadratureDepth = kHierarchicalDefaults.quadratureDepth;
    double quadratureTolerance = kHierarchicalDefaults.quadratureTolerance;
    std::size_t maxInitialLinks = kHierarchicalDefaults.maxInitialLinks;
    std::size_t maxLinks = kHierarchicalDefaults.maxLinks;
    bool linearPush = kHierarchicalDefaults.linearPush;
    bool finalGather = kHierarchicalDefaults.finalGather;
    int finalGatherRays = kHierarchicalDefaults.finalGatherRays;
    std::string hierarchySolver{toString(kHierarchicalDefaults.solver)};
    bool solveBounds = kHierarchicalDefaults.alwaysSolveBounds;
    std::uint64_t seed = kHierarchicalDefaults.seed;

    // hierarchical-dm
    double dmMeshSize = kDMDefaults.displayMesh.refineSize;
    int gatherRays = kDMDefaults.gatherRays;
    int indirectRays = kDMDefaults.indirectRays;
    bool noDmSplit = !kDMDefaults.splitElements;
    int dmMaxEmitters = kDMDefaults.discontinuities.maxEmitters;
    double dmMinOccluderEdge = kDMDefaults.discontinuities.minOccluderEdge;
    int dmMaxSegmentsPerPatch = kDMDefaults.discontinuities.maxSegmentsPerPatch;

    int threads = 0;                  ///< copied from --threads
    std::uint64_t snapshotEvery = 0;  ///< copied from --pvd-every
};

/// Names accepted by --method, in the order shown by --help.
const std::vector<std::string>& methodNames();

/// Declare the method options on a subcommand (groups "Method", "Mesh", ...).
void addMethodOptions(CLI::App& app, MethodOptions& o);

/// Options shared by every subcommand that runs a method.
struct RunOptions {
    int threads = 0;  ///< 0: all cores
    bool quiet = false;
};
void addRunOptions(CLI::App& app, RunOptions& o);

/// Apply a scene file's [options] table to the options of `app` that the
/// command line did not give (count() == 0). Unknown keys and bad values are
/// input errors of the scene file. Returns the names applied.
std::vector<std::string> applySceneOptions(CLI::App& app, const SceneSource& src,
                                           const std::string& sceneArg);

/// Every option of `app` with its value and where it came from
/// ("command line", "scene file" or "default"), for stats.json.
nlohmann::json parametersJson(const CLI::App& app, const std::vector<std::string>& fromScene);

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

/// Run one method end to end. The single dispatch point: a new method is
/// added here and in methodNames().
MethodResult runMethod(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                       const Snapshot& snapshot, const ProgressCallback& progress);

/// The hierarchical methods (hierarchical.cpp: hierarchy/ is included there
/// only, its PassCallback clashes with the solvers' adaptive PassCallback).
MethodResult runHierarchical(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                             const Snapshot& snapshot, const ProgressCallback& progress);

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

/// A CSV table with a header line; `#` lines and blank lines are skipped.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::vector<int> lines;  ///< source line of each row
    /// Index of column `name`; an InputError naming `file` if absent.
    int column(const std::string& name, const std::string& file) const;
};
Csv readCsv(const std::string& path);
double csvNumber(const std::string& cell, const std::string& file, int line,
                 const std::string& column);
Command addSamplePointsCommand(CLI::App& app);
Command addImageErrorCommand(CLI::App& app);

}  // namespace hrad::cli
