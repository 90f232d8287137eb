// Progressive refinement radiosity (Cohen, Chen, Wallace, Greenberg 1988):
// shoot the unshot radiosity of one element at a time, largest unshot power
// first, computing the shooter's form factors on the fly, so that no matrix is
// ever stored and an image is available after every shot.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/option_fields.h>
#include <hrad/core/progress.h>
#include <hrad/core/scene.h>
#include <hrad/core/uniform_mesh.h>
#include <hrad/solvers/radiosity_solvers.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace hrad {
class Visibility;
}  // namespace hrad

namespace hrad::solvers {

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

struct ProgressiveOptions {
    /// Stop when the unshot power is below this fraction of the emitted power.
    /// Default 1e-3.
    double tolerance = 1e-3;
    /// Most shots. Default 100000.
    std::uint64_t maxShots = 100000;
    /// Add the ambient term (Cohen et al. 1988) to the radiosity handed out for
    /// display (snapshots, the final MeshSolution); never to the solution
    /// state. Default true.
    bool ambient = true;
    /// Gauss points per axis on the receiver. Default 3.
    int quadratureOrder = 3;
    /// polygonFormFactor's relTol (see FormFactorOptions). Default 1e-3.
    double quadratureTolerance = 1e-3;
    /// Shadow rays per shooter-receiver pair; 0 ignores occlusion. Default 16.
    int shadowRays = 16;
    /// Call the shot callback every this many shots (0 = never). Default 0.
    std::uint64_t callbackEvery = 0;

    /// The fields under their option names (its fieldsJson).
    nlohmann::json toJson() const;

    /// The options of the shooting, each declared once
    /// (core/option_fields.h); the shared ones are declared by the caller.
    template <class V>
    void fields(V&& v) {
        const std::string pr = "Progressive";
        v(tolerance, {.name = "tolerance", .shared = true});
        v(maxShots,
          positive(
              {.name = "max-shots", .group = pr, .doc = "Most shots of progressive refinement"}));
        v(ambient, {.name = "ambient",
                    .group = pr,
                    .doc = "Add the ambient term (Cohen et al. 1988) to the displayed radiosity"});
        v(quadratureOrder, {.name = "quadrature-order", .shared = true});
        v(quadratureTolerance, {.name = "quadrature-tolerance", .shared = true});
        v(shadowRays, {.name = "shadow-rays", .shared = true});
        v(callbackEvery, {.name = "callback-every", .shared = true});
    }
};

#pragma GCC diagnostic pop

/// The state handed to the shot callback.
struct ShotState {
    std::uint64_t shot = 0;            ///< shots done so far
    double unshotFraction = 1.0;       ///< unshot power / emitted power
    std::span<const Color> radiosity;  ///< without the ambient term
    std::span<const Color> unshot;     ///< unshot radiosity Delta B
    Color ambient{0.0};                ///< the ambient term (whether used or not)
};
using ShotCallback = std::function<void(const ShotState&)>;

struct ProgressiveResult {
    std::vector<Color> radiosity;  ///< without the ambient term
    std::vector<Color> unshot;
    Color ambient{0.0};
    std::uint64_t shots = 0;
    double unshotFraction = 1.0;
    bool converged = false;
    std::vector<double> history;  ///< unshot fraction before each shot, and at the end
    std::uint64_t rays = 0;
    std::uint64_t formFactors = 0;  ///< polygonFormFactor evaluations
    EnergyBalance energy;           ///< accounted shot by shot
    double seconds = 0.0;
};

/// Ambient term of Cohen et al. 1988: with the area-averaged reflectance
/// rho_avg and the overall interreflection factor R = 1 / (1 - rho_avg),
///   ambient = R * sum_i A_i DeltaB_i / sum_i A_i,
/// and the displayed radiosity of element i is B_i + rho_i * ambient.
Color ambientTerm(const RadiositySystem& sys, std::span<const Color> unshot);

/// Shoot until the unshot fraction falls below opts.tolerance or
/// opts.maxShots is reached. Each shot from j adds, to every receiver i that
/// faces it, Delta rho_i F_ij Delta B_j with F_ij = polygonFormFactor(i, j) x
/// weightedVisibleFraction (seeded by hashSeed(min(i,j), max(i,j)), the same factors as
/// assembleFormFactors), receivers in parallel; deterministic for any thread
/// count. Starts from B = Delta B = E.
ProgressiveResult shootProgressive(const Scene& scene, const Visibility& vis,
                                   const UniformMesh& mesh, const ProgressiveOptions& opts = {},
                                   const ShotCallback& onShot = {},
                                   const ProgressCallback& progress = {});

}  // namespace hrad::solvers
