// The form-factor matrix of a uniform mesh (Cohen and Wallace 1993, ch. 4 and
// 5): F_ij, the fraction of energy leaving element i that arrives at element
// j, stored sparse by rows (CSR) so that gathering is a cache-friendly loop.
#pragma once

#include <hrad/core/option_fields.h>
#include <hrad/core/progress.h>
#include <hrad/core/scene.h>
#include <hrad/core/uniform_mesh.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string_view>
#include <vector>

namespace hrad {
class Visibility;
}  // namespace hrad

namespace hrad::solvers {

enum class FormFactorMethod {
    /// Unoccluded F_ij and F_ji each by Gauss quadrature of Lambert's
    /// point-polygon formula (polygonFormFactor), times one kernel-weighted
    /// visible fraction from stratified shadow rays shared by both directions
    /// (weightedVisibleFraction).
    Quadrature,
    /// One hemicube (Cohen and Greenberg 1985) per element at its centroid;
    /// pixel hits are mapped to elements with UniformMesh::locate.
    Hemicube,
};
std::string_view toString(FormFactorMethod m);
/// "quadrature" or "hemicube"; throws Error naming the valid choices otherwise.
FormFactorMethod parseFormFactorMethod(std::string_view name);
/// The parser as option fields read it (core/option_fields.h).
inline void fromString(std::string_view s, FormFactorMethod& m) {
    m = parseFormFactorMethod(s);
}

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

struct FormFactorOptions {
    FormFactorMethod method = FormFactorMethod::Quadrature;  ///< default quadrature
    /// Gauss points per axis on the receiver (quadrature). Default 3.
    int quadratureOrder = 3;
    /// Relative tolerance of polygonFormFactor's adaptive split of the
    /// receiver near touching pairs (its relTol). 1e-3 keeps the area-weighted
    /// error of the factors near 1e-4 at a fifth of the cost of 1e-6.
    /// Default 1e-3.
    double quadratureTolerance = 1e-3;
    /// Stratified, jittered shadow rays per element pair (quadrature); 0 treats
    /// every pair as unoccluded. Default 16.
    int shadowRays = 16;
    /// Pixels along the hemicube's top face (hemicube). Default 64.
    int hemicubeResolution = 64;
    /// Refuse, before any form factor is computed, an assembly whose storage
    /// (plus reservedBytes) would exceed this many bytes. Default 8 GiB.
    std::size_t memoryLimit = std::size_t(8) << 30;
    /// Memory the caller needs beside the matrix (a solver's work space),
    /// counted against memoryLimit. Default 0.
    std::size_t reservedBytes = 0;
    /// Further copies of the matrix the caller will make (1 for the transpose
    /// that Southwell relaxation builds), counted against memoryLimit. Default 0.
    int extraCopies = 0;

    /// The fields under their option names (its fieldsJson).
    nlohmann::json toJson() const;

    /// The options of the form-factor matrix, each declared once
    /// (core/option_fields.h); the shared ones are declared by the caller.
    template <class V>
    void fields(V&& v) {
        const std::string ff = "Form factors";
        v(method, {.name = "form-factor",
                   .group = ff,
                   .doc = "Form-factor method of the uniform matrix: quadrature (Lambert's "
                          "formula by Gauss quadrature, times a shadow-ray visible fraction) or "
                          "hemicube (Cohen and Greenberg 1985)",
                   .choices = {"quadrature", "hemicube"}});
        v(quadratureOrder, {.name = "quadrature-order", .shared = true});
        v(quadratureTolerance, {.name = "quadrature-tolerance", .shared = true});
        v(shadowRays, {.name = "shadow-rays", .shared = true});
        v(hemicubeResolution,
          within({.name = "hemicube-resolution",
                  .group = ff,
                  .doc = "Pixels along the hemicube's top face (--form-factor hemicube)"},
                 2, 8192));
        v(memoryLimit, {.name = "memory-limit", .unit = "bytes", .shared = true});
    }
};

#pragma GCC diagnostic pop

/// Sparse rows: row i holds F_ij for the j with a nonzero factor, columns
/// ascending.
struct FormFactorMatrix {
    std::size_t n = 0;
    std::vector<std::uint64_t> rowOffset{0};  ///< row i: [rowOffset[i], rowOffset[i+1])
    std::vector<std::uint32_t> column;
    std::vector<double> value;

    // What the assembly cost.
    std::uint64_t rays = 0;         ///< rays cast (Visibility::raysCast difference)
    std::uint64_t formFactors = 0;  ///< polygonFormFactor evaluations, or hemicubes cast
    std::uint64_t pairs = 0;  ///< pairs passing the plane culling (quadrature); nonzeros (hemicube)
    double seconds = 0.0;

    std::size_t nonzeros() const { return column.size(); }
    /// sum_j F_ij: 1 in a closed scene, less where energy escapes.
    double rowSum(std::size_t i) const;
    /// F_ij, or 0 if not stored (binary search in row i).
    double at(std::size_t i, std::size_t j) const;
    std::size_t bytes() const;
};

/// Assemble the form-factor matrix of `mesh`. Pairs where one element lies
/// wholly behind the other's plane are skipped; surfaces are one-sided
/// (Material::twoSided is not used here). The hemicube is placed at each
/// element's centroid and oriented by its patch's frame. Rows are computed in parallel
/// (TBB); every entry depends only on its pair (shadow-ray seed hashSeed(i, j),
/// i < j), so the result is identical for any thread count.
/// Throws Error, before computing anything, if the storage would exceed
/// opts.memoryLimit; the message says to use fewer elements, a larger maximum
/// edge, or to raise the memory limit.
FormFactorMatrix assembleFormFactors(const Scene& scene, const Visibility& vis,
                                     const UniformMesh& mesh, const FormFactorOptions& opts = {},
                                     const ProgressCallback& progress = {});

/// The transpose (row j holds F_ij for all i): column access for Southwell
/// relaxation.
FormFactorMatrix transposed(const FormFactorMatrix& f);

/// Bytes of a CSR matrix with n rows and `nonzeros` entries.
std::size_t csrBytes(std::size_t n, std::size_t nonzeros);

/// The message of a refused allocation: what was asked, the limit, and what to
/// change.
[[noreturn]] void throwMemoryLimit(std::string_view what, std::size_t elements, std::size_t bytes,
                                   std::size_t limit);

}  // namespace hrad::solvers
