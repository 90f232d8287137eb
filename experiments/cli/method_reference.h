// A meshed solution as a reference ("uniform:max-edge-relative=0.02"): its
// specification as `hrad solve` options, solved through the cache of
// hrad/evaluation/reference_cache.h so that a sweep solves it once.
#pragma once

#include "commands.h"

#include <hrad/evaluation/reference_cache.h>
#include <hrad/evaluation/reference_points.h>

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

/// --cache-dir and --no-cache.
void addCacheOptions(CLI::App& app, evaluation::CacheOptions& o);

/// The solution of `ref` on `scene` through the cache (cachedSolve of
/// hrad/evaluation/reference_cache.h), solved by runMethod on a miss.
evaluation::ReferenceSolution solveReference(const MethodReference& ref, const Scene& scene,
                                             const Visibility& vis,
                                             const evaluation::CacheOptions& cache);

/// A meshed reference at `pointsFile`'s points, or at 16 stratified points
/// per patch (seed 1, as `hrad sample-points`); its vertex reconstruction.
evaluation::ReferenceInput referenceFromMethod(const Scene& scene, const Visibility& vis,
                                               const std::string& spec,
                                               const std::string& pointsFile,
                                               const evaluation::CacheOptions& cache, int threads);

}  // namespace hrad::cli
