// Monte Carlo reference radiosity at surface points, independent of any mesh:
// the judge of every meshed solution.
#pragma once

#include <hrad/core/scene.h>
#include <hrad/core/visibility.h>

#include <cstdint>
#include <vector>

namespace hrad::solvers {

struct SurfacePoint {
    Vec3 position;
    Vec3 normal;
    int patch = -1;  ///< found by findPatch() when -1
};

struct PathReferenceOptions {
    int minPaths = 256;      ///< paths per point before the error target is checked
    int maxPaths = 1 << 16;  ///< hard cap per point
    double targetRelError =
        0.0;  ///< stop a point when se / |B| (luminance) falls below; 0 = run minPaths
    int rouletteDepth = 3;  ///< bounces before Russian roulette starts
    int lightSamples = 1;   ///< emitter samples (next-event estimation) per vertex
    std::uint64_t seed = 1;
};

struct PointEstimate {
    Color radiosity{0.0};
    Color standardError{0.0};
    int paths = 0;
};

/// The patch a point lies on: in its plane within 1e-6 of the scene diameter,
/// inside its polygon, normal agreeing; -1 if none.
int findPatch(const Scene& scene, Vec3 position, Vec3 normal);

/// Radiosity B = E + rho * H at each point, with H the irradiance estimated by
/// path tracing: diffuse bounces by cosine sampling, next-event estimation on
/// the emitters (chosen by power, uniform on their area), Russian roulette
/// after `rouletteDepth` bounces (Arvo and Kirk 1990). Each point has its own
/// random stream, so results do not depend on the thread count.
std::vector<PointEstimate> pathTraceRadiosity(const Scene& scene, const Visibility& vis,
                                              std::vector<SurfacePoint> points,
                                              const PathReferenceOptions& opts);

/// A reproducible set of `perPatch` stratified points on every patch
/// (position and normal, patch set).
std::vector<SurfacePoint> samplePatchPoints(const Scene& scene, int perPatch, std::uint64_t seed);

}  // namespace hrad::solvers
