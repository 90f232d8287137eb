// An on-disk cache of solved meshed references, keyed by the scene's content
// and every parameter of the method, so that a sweep solves a fine reference
// once. An entry is a .vtp (the solution's arrays, as mesh.vtp: ParaView
// opens it) and a .json note of what it holds: the key, the SHA-256 of the
// .vtp, the specification, the scene files and the method's statistics.
#pragma once

#include <hrad/core/solution.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>

namespace hrad::evaluation {

/// Where solved references are kept.
struct CacheOptions {
    std::string dir;       ///< empty: defaultCacheDir()
    bool noCache = false;  ///< neither read nor write the cache
};

/// $XDG_CACHE_HOME/hrad, else $HOME/.cache/hrad, else .hrad-cache.
std::filesystem::path defaultCacheDir();

/// SHA-256 (hex) of the scene's geometry and materials: every patch's
/// vertices, material and group, every material's reflectance, emission and
/// sidedness. Independent of file names, comments and the camera.
std::string sceneDigest(const Scene& scene);

/// What a cached reference is: the method, its options as serialised (every
/// option by name with its value; the parameters part of the key) and the
/// specification it was given as (for messages and the note).
struct CacheRequest {
    std::string method;
    nlohmann::json parameters;
    std::string spec;
};

/// SHA-256 (hex) of the cache format, the hrad version, the scene digest and
/// the parameters.
std::string cacheKey(const Scene& scene, const CacheRequest& request);

struct ReferenceSolution {
    MeshSolution solution;
    bool fromCache = false;         ///< loaded instead of solved
    std::string key;                ///< cacheKey()
    std::filesystem::path file;     ///< the cache's .vtp (empty with the cache off)
    nlohmann::json toJson() const;  ///< spec-independent part for stats.json
};

/// The solution of `request` on `scene`: loaded from the cache when a valid
/// entry of its key is there, else `solve()`d and stored (a cache that cannot
/// be written is a warning). An entry whose note, checksum, array sizes or
/// values (not finite) do not hold is reported and solved again.
ReferenceSolution cachedSolve(const Scene& scene, const CacheRequest& request,
                              const CacheOptions& cache,
                              const std::function<MeshSolution()>& solve);

/// The cache entry's .vtp content of `sol`, and back; readCacheEntry checks
/// sizes, indices and finiteness and throws Error naming `file` otherwise.
PolyData cacheEntry(const Scene& scene, const MeshSolution& sol);
MeshSolution readCacheEntry(const PolyData& data, const Scene& scene, const std::string& file);

}  // namespace hrad::evaluation
