// Adaptive subdivision with substructuring (Cohen, Greenberg, Immel, Brock
// 1986): patches (a coarse uniform mesh) shoot and gather among themselves,
// elements (quadtree leaves inside each patch) only receive. Form factors are
// element-to-patch (an M x N matrix); the patch-to-patch factors are their
// area-weighted averages,
//   F_PQ = sum_{e in P} (A_e / A_P) F_eQ,
// the N x N patch system is solved, and element radiosities are gathered from
// the patch radiosities,
//   B_e = E_e + rho_e sum_Q F_eQ B_Q,
// so a patch's radiosity is exactly the area-weighted average of its elements.
// Elements whose radiosity differs from a neighbour's by more than a threshold
// are split and only their new rows are computed: the refinement is
// incremental.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/option_fields.h>
#include <hrad/core/progress.h>
#include <hrad/core/scene.h>
#include <hrad/core/uniform_mesh.h>
#include <hrad/solvers/element_geometry.h>
#include <hrad/solvers/radiosity_solvers.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <vector>

namespace hrad {
class Visibility;
}  // namespace hrad

namespace hrad::solvers {

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

struct AdaptiveOptions {
    /// The patches of the substructuring: each scene patch split into a coarse
    /// uniform mesh. Default 4 per scene patch.
    UniformMeshOptions coarse{0.0, 0.0, 4};
    /// Quadtree levels every patch is split into before the first solve.
    /// Default 1 (four elements per patch).
    int initialLevels = 1;
    /// Deepest quadtree level below a patch. Default 5.
    int maxLevels = 5;
    /// Split an element when the luminance of its radiosity differs from a
    /// neighbour's by more than this fraction of the area-weighted mean
    /// luminance of the whole solution (power / area: the same in mm and m).
    /// Neighbours are the leaves of the same scene patch whose bounding
    /// rectangles in the patch's frame touch (for quads aligned with the
    /// patch frame: the elements sharing an edge or a vertex). Default 0.1.
    double threshold = 0.1;
    /// Do not split elements whose longest edge is below this fraction of the
    /// scene diameter. Default 0 (only maxLevels limits depth).
    double minEdgeRelative = 0.0;
    /// Element budget: splits stop (largest differences first) when the
    /// number of elements would exceed it. Default 4000.
    std::size_t maxElements = 4000;
    /// Most solve-subdivide passes. Default 8.
    int maxPasses = 8;
    /// Gauss points per axis on the receiving element. Default 3.
    int quadratureOrder = 3;
    /// polygonFormFactor's relTol (see FormFactorOptions). Default 1e-3.
    double quadratureTolerance = 1e-3;
    /// Shadow rays per element-patch pair; 0 ignores occlusion. Default 16.
    int shadowRays = 16;
    /// Patch system: Gauss-Seidel to this relative residual, warm-started from
    /// the previous pass. Default 1e-6.
    double tolerance = 1e-6;
    /// Patch system: most sweeps per pass. Default 1000.
    int maxIterations = 1000;
    /// Refuse up front if the element-to-patch rows for maxElements elements
    /// could exceed this many bytes. Default 8 GiB.
    std::size_t memoryLimit = std::size_t(8) << 30;

    /// The fields under their option names (its fieldsJson), the coarse
    /// mesh's under "coarse".
    nlohmann::json toJson() const;

    /// The options of the substructuring, each declared once
    /// (core/option_fields.h); the shared ones (and the coarse mesh) are
    /// declared by the caller.
    template <class V>
    void fields(V&& v) {
        const std::string ad = "Adaptive";
        v(initialLevels,
          within({.name = "initial-levels",
                  .group = ad,
                  .doc = "Quadtree levels below every coarse patch before the first solve"},
                 0, 12));
        v(maxLevels, within({.name = "max-levels",
                             .group = ad,
                             .doc = "Deepest quadtree level below a coarse patch"},
                            0, 16));
        v(threshold, positive({.name = "threshold",
                               .group = ad,
                               .doc = "Split an element whose luminance differs from a "
                                      "neighbour's by more than this fraction of the mean "
                                      "luminance"}));
        v(minEdgeRelative,
          nonNegative({.name = "min-edge-relative",
                       .group = ad,
                       .doc = "Do not split elements whose longest edge is below this fraction "
                              "of the scene diameter",
                       .unit = "scene diameter"}));
        v(maxElements, positive({.name = "max-elements",
                                 .group = ad,
                                 .doc = "Element budget of the adaptive method"}));
        v(maxPasses, {.name = "max-passes", .shared = true});
        v(quadratureOrder, {.name = "quadrature-order", .shared = true});
        v(quadratureTolerance, {.name = "quadrature-tolerance", .shared = true});
        v(shadowRays, {.name = "shadow-rays", .shared = true});
        v(tolerance, {.name = "tolerance", .shared = true});
        v(maxIterations, {.name = "max-iterations", .shared = true});
        v(memoryLimit, {.name = "memory-limit", .unit = "bytes", .shared = true});
    }
};

#pragma GCC diagnostic pop

struct AdaptiveResult {
    ElementSet elements;                ///< leaf elements
    std::vector<int> level;             ///< quadtree depth below the element's patch
    std::vector<int> coarsePatch;       ///< index of the element's patch (coarse element)
    std::vector<Color> radiosity;       ///< per leaf element
    std::vector<Color> patchRadiosity;  ///< per coarse patch
    std::size_t patches = 0;            ///< N, coarse patches
    int passes = 0;
    int iterations = 0;           ///< Gauss-Seidel sweeps over all passes
    double residual = 0.0;        ///< relative residual of the last patch solve
    std::vector<double> history;  ///< patch-system residual after every sweep, all passes
    std::vector<std::size_t> elementsPerPass;
    bool budgetReached = false;
    std::uint64_t rays = 0;
    std::uint64_t formFactors = 0;  ///< element-to-patch polygonFormFactor evaluations
    std::size_t storedFactors = 0;  ///< nonzero element-to-patch factors of the leaves
    EnergyBalance energy;           ///< over the leaf elements, H_e = sum_Q F_eQ B_Q
    double seconds = 0.0;
};

/// Called after every pass's solve, before the next subdivision; `pass`
/// counts from 0.
using PassCallback = std::function<void(int pass, const AdaptiveResult& current)>;

/// Run the refine-solve loop until no element needs splitting, the element
/// budget or maxPasses is reached. Deterministic for any thread count.
AdaptiveResult solveSubstructured(const Scene& scene, const Visibility& vis,
                                  const AdaptiveOptions& opts = {}, const PassCallback& onPass = {},
                                  const ProgressCallback& progress = {});

}  // namespace hrad::solvers
