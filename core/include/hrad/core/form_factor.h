// Form-factor kernels. F_ij is the fraction of the energy leaving i that
// arrives at j; gathering reads B_i = E_i + rho_i * sum_j F_ij B_j.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/sampling.h>

#include <cstdint>
#include <span>
#include <vector>

namespace hrad {

class Visibility;

/// Lambert's closed form for the unoccluded form factor from a differential
/// area at `p` with unit normal `n` to a planar polygon (vertices
/// counter-clockwise about the polygon's emitting side):
///   F = 1/(2 pi) sum_i gamma_i n . (R_i x R_i+1) / |R_i x R_i+1|.
/// The polygon is first clipped to the receiver's upper hemisphere, so the
/// result is exact for any placement; a point behind a one-sided polygon
/// receives nothing from it.
double pointPolygonFormFactor(Vec3 p, Vec3 n, std::span<const Vec3> poly, bool twoSided = false);
/// The same with the source's unit emitting normal `sourceNormal` already
/// known: the allocation-free inner loop of every quadrature and oracle.
double pointPolygonFormFactor(Vec3 p, Vec3 n, std::span<const Vec3> poly, Vec3 sourceNormal,
                              bool twoSided);

/// The n-point Gauss-Legendre rule on [-1, 1], 1 <= n <= 32: nodes
/// ascending, weights summing to 2 (the table every quadrature here uses).
void gaussLegendre(int n, double* nodes, double* weights);

/// Points and weights of a Gauss rule on a convex polygon; weights sum to
/// its area. Quads use a bilinear tensor Gauss-Legendre rule, other
/// polygons a fan of collapsed (Duffy) tensor rules; `order` points per axis.
struct QuadratureRule {
    std::vector<Vec3> points;
    std::vector<double> weights;
};
QuadratureRule polygonQuadrature(std::span<const Vec3> poly, int order);

/// Unoccluded polygon-to-polygon form factor F_rs = 1/A_r integral over the
/// receiver of the Lambert point-to-polygon factor, by Gauss quadrature of
/// `order` points per axis. Where the two polygons are close compared with
/// their size (touching or sharing an edge, where the kernel is singular) the
/// receiver is split adaptively until two levels agree to `relTol`.
double polygonFormFactor(std::span<const Vec3> receiver, Vec3 receiverNormal,
                         std::span<const Vec3> source, int order = 3, double relTol = 1e-6,
                         int maxDepth = 6);

/// Fraction of `rays` stratified, jittered shadow rays between the two
/// polygons that are unblocked. Deterministic for a given seed.
double visibleFraction(const Visibility& vis, std::span<const Vec3> receiver, int receiverPatch,
                       std::span<const Vec3> source, int sourcePatch, int rays, std::uint64_t seed);

/// The visible share of the transport between the two polygons (unit
/// normals facing each other): the same rays as visibleFraction, each
/// weighed by the point-pair kernel cos cos / r^2 (weighted_visibility.h).
/// Times the unoccluded form factor it estimates the occluded one, either
/// way (F_rs and F_sr), where the plain fraction of rays darkens every partly
/// occluded pair (issue 12). Deterministic for a given seed.
double weightedVisibleFraction(const Visibility& vis, std::span<const Vec3> receiver,
                               Vec3 receiverNormal, int receiverPatch, std::span<const Vec3> source,
                               Vec3 sourceNormal, int sourcePatch, int rays, std::uint64_t seed);

struct Estimate {
    double value = 0.0;
    double standardError = 0.0;
};

/// Independent Monte Carlo estimate of F_rs: uniform point pairs, kernel
/// cos_r cos_s / (pi r^2) * A_s, with visibility when `vis` is given.
Estimate monteCarloFormFactor(std::span<const Vec3> receiver, Vec3 receiverNormal,
                              std::span<const Vec3> source, Vec3 sourceNormal, int samples,
                              std::uint64_t seed, const Visibility* vis = nullptr,
                              int receiverPatch = -1, int sourcePatch = -1);

/// Hemicube of Cohen and Greenberg (1985): a full top face of res x res pixels
/// and four half side faces of res x res/2, each pixel carrying its delta form
/// factor. Pixel rays are cast through Embree, which is an item buffer sampled
/// at pixel centres.
class Hemicube {
  public:
    explicit Hemicube(int resolution);
    int resolution() const { return res_; }
    /// Sum of all delta form factors (tends to 1 as resolution grows).
    double totalDeltaFormFactor() const;

    /// Cast every pixel ray from `p` (normal `n`, on patch `patch`) and call
    /// `hit(patchHit, pointHit, deltaFormFactor)` for every pixel that sees a
    /// surface. Returns the number of rays cast.
    template <class F>
    std::size_t cast(const Visibility& vis, Vec3 p, Vec3 n, int patch, F&& hit) const;

    struct Pixel {
        Vec3 dir;  ///< in the hemicube's frame: z along the normal
        double dff;
    };
    const std::vector<Pixel>& pixels() const { return pixels_; }

  private:
    int res_;
    std::vector<Pixel> pixels_;
};

/// Form factors from a point on patch `patch` to every patch, by hemicube:
/// out[j] accumulates the delta form factors of pixels that see patch j.
void hemicubePatchFormFactors(const Hemicube& hc, const Visibility& vis, Vec3 p, Vec3 n, int patch,
                              std::span<double> out);

}  // namespace hrad

#include <hrad/core/form_factor_hemicube.inl>
