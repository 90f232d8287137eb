// A meshed solution as a reference ("uniform:max-edge-relative=0.02"): its
// specification, and an on-disk cache of solved references keyed by the
// scene's content and every parameter of the method, so that a sweep solves
// the fine reference once.
#pragma once

#include "commands.h"

#include <hrad/solvers/path_reference.h>

#include <filesystem>
#include <string>

namespace hrad::cli {

/// A method and its options as given by a reference specification
///   METHOD                      the method with its default options
///   METHOD:N                    N elements per patch
///   METHOD:KEY=VALUE[,KEY=VALUE] any method option of `hrad solve` by its
///                               long name, e.g. uniform:max-edge-relative=0.02
///   METHOD:N,KEY=VALUE,...      both; a flag is KEY alone (no-ambient)
/// Options not named keep their defaults (not those of the method being
/// judged), so one reference serves every run of a sweep.
struct MethodReference {
    std::string spec;
    MethodOptions options;
    /// Every method option with its value: the parameters part of the cache key.
    nlohmann::json parameters;
};

/// True if `s` names a method ("uniform", "uniform:...") rather than a file.
bool isMethodReference(const std::string& s);

/// Parse a specification; an Error naming `what` (the option) if it is malformed.
MethodReference parseMethodReference(const std::string& spec, const std::string& what);

/// Where solved references are kept.
struct CacheOptions {
    std::string dir;       ///< empty: defaultCacheDir()
    bool noCache = false;  ///< neither read nor write the cache
};
void addCacheOptions(CLI::App& app, CacheOptions& o);

/// $XDG_CACHE_HOME/hrad, else $HOME/.cache/hrad, else .hrad-cache.
std::filesystem::path defaultCacheDir();

/// SHA-256 (hex) of the scene's geometry and materials: every patch's
/// vertices, material and group, every material's reflectance, emission and
/// sidedness. Independent of file names, comments and the camera.
std::string sceneDigest(const Scene& scene);

struct ReferenceSolution {
    MeshSolution solution;
    bool fromCache = false;         ///< loaded instead of solved
    std::string key;                ///< SHA-256 of scene digest, version and parameters
    std::filesystem::path file;     ///< the cache file (empty with the cache off)
    nlohmann::json toJson() const;  ///< spec-independent part for stats.json
};

/// The solution of `ref` on `scene`: loaded from the cache when its key is
/// there, else solved and stored (a cache that cannot be written is a warning).
ReferenceSolution solveReference(const MethodReference& ref, const Scene& scene,
                                 const Visibility& vis, const CacheOptions& cache);

/// The points of a CSV with columns x,y,z,nx,ny,nz, each located on its
/// patch; an InputError naming the file and line for a point on no patch.
std::vector<SurfacePoint> readSurfacePoints(const Csv& csv, const std::string& file,
                                            const Scene& scene);

/// A solution's values at surface points: element value and vertex reconstruction.
struct PointValues {
    std::vector<Color> cell, vertex;
};
PointValues evaluateAt(const Scene& scene, const MeshSolution& sol,
                       const std::vector<SurfacePoint>& points);

/// Binary round trip of a MeshSolution (the cache file format); read throws
/// Error on a truncated or foreign file.
std::string serializeSolution(const MeshSolution& sol, const std::string& key);
MeshSolution deserializeSolution(const std::string& bytes, const std::string& key,
                                 const std::string& file);

}  // namespace hrad::cli
