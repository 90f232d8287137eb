// The unoccluded form factor of a link: the area average over the receiver
// element of Lambert's point-to-polygon factor F(x) (docs/architecture.md, "Core
// algorithms"), with the range of the values it sampled. The rule takes the
// receiver's corners and centre (weights 1/12 per corner and 2/3 at the
// centre for a quad, which integrates cubics but x^2 y^2 exactly on a
// parallelogram, and linear functions on any quad, whose centre sample is
// then placed off the vertex mean; 1/12 and 3/4 for a triangle, exact for
// quadratics), and
// splits the receiver into quarters until the estimated error is within the
// tolerance (a quad longer than twice its width is first cut across its
// long direction into pieces no longer than that, each split so: quarters
// of a needle stay needles, whose two levels can agree by chance). The estimate is a priori on a cell far from the source compared
// with its size (the rule's order times the cell's radius over its distance,
// and the change of the height above the source's plane, which the factor is
// proportional to); a far cell that one split would not settle takes a
// 16-point Gauss-Legendre product rule of degree 6 or 7 instead where that
// order's estimate allows; near the source it is the difference of two levels,
// after at least one split, and down to the depth limit in a cell that
// holds a corner of the source lying on the receiver away from the cell's
// corners (F jumps there, and two levels can agree by chance). A receiver
// that the source's plane crosses is integrated over its part in front of
// that plane (F is 0 behind it, and kinks along the line). The samples
// double as the estimated
// bounds of Lischinski et al. 1994 (Lambert's exact value at the receiver's
// vertices and interior points), so the estimate costs no extra evaluations.
#pragma once

#include <hrad/core/math.h>

#include <hrad/core/form_factor.h>
#include <hrad/core/lambert_kernel.h>

#include <span>

namespace hrad::hierarchy {

/// Lambert's formula for the unoccluded factor from a point `p` with unit
/// normal `n` to convex polygon `poly`, counter-clockwise about its unit
/// emitting normal `sn` (one-sided: 0 behind it); the polygon is clipped to
/// p's upper hemisphere. Allocation-free: core's SIMD kernel, one-sided.
inline double lambertFormFactor(Vec3 p, Vec3 n, std::span<const Vec3> poly, Vec3 sn) {
    return hrad::lambertFormFactor(LambertSource(poly, sn), p, n);
}

struct ElementFormFactor {
    double mean = 0.0;          ///< area-averaged F_rs
    double lo = 0.0, hi = 0.0;  ///< smallest and largest sampled F(x)
    int evaluations = 0;
    /// Estimated absolute error of `mean` (0 for the base rule alone,
    /// maxDepth = 0, which estimates nothing).
    double error = 0.0;
    /// The part of `error` from cells where maxDepth stopped the splitting
    /// before their estimate met their share of the tolerance (0 where the
    /// rule converged everywhere): a contact, where the kernel is singular
    /// along the shared edge, or a source next to the receiver.
    double unmetError = 0.0;
    /// Least-squares gradient of F(x) over the receiver (in its plane, world
    /// coordinates) from the corner and centre samples: the linear part of the
    /// kernel that hierarchical push-down can carry to sub-elements.
    Vec3 gradient{0.0};
    /// The base rule's samples of a quad (4 corners, centre) or a triangle
    /// (3 corners, centre), for a finer call to start from; count 0 else.
    double samples[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    int sampleCount = 0;
};

/// F_rs of convex receiver `r` (unit normal `nr`) to convex source `s` (unit
/// emitting normal `ns`); both counter-clockwise about their normals.
/// `relTol` bounds the estimated error relative to the result (`error`
/// holds the estimate; where `maxDepth` stops the splitting it may exceed
/// the tolerance); at most `maxDepth` levels of splitting; maxDepth = 0 gives the
/// base rule only (five samples on a quad). Receiver points within a
/// millionth of the receiver's size of the source's plane are moved that far
/// in front of it, so corners on an edge shared with the source take F's
/// limit there rather than 0.
/// `base`, if given, is an earlier result for the same r and s (any relTol
/// and maxDepth): its base-rule samples are reused, not evaluated again; the
/// result is the same. With maxDepth > 0 a receiver that the source's plane
/// crosses is clipped to its front first (its samples are then not the
/// base rule's: sampleCount 0, and `base` is not used).
/// `extra` points get Lambert's factor to s into `extraValues` in the base
/// rule's SIMD batch (a quad's five samples leave three of eight lanes
/// free), as they are (not moved off the source's plane) and outside lo
/// and hi; they must lie in the receiver's plane. Each value is
/// lambertFormFactor(extra[i], nr, s, ns) to the bit where s lies in front
/// of that plane; a source that crosses it is clipped to its front once
/// for all points (the kernel would clip it at each point), which changes
/// values by rounding alone.
/// `farFieldTolerance` > 0: the rule's samples (not the extra points) take
/// the far-field form of Lambert's factor (far_field.h) where its bound on
/// the relative error is within it; the largest bound taken, times the
/// result, is added to `error` (and the samples kept in `samples` are then
/// the far field's where it applied).
ElementFormFactor elementFormFactor(std::span<const Vec3> r, Vec3 nr, std::span<const Vec3> s,
                                    Vec3 ns, double relTol, int maxDepth,
                                    const ElementFormFactor* base = nullptr,
                                    std::span<const Vec3> extra = {},
                                    double* extraValues = nullptr,
                                    double farFieldTolerance = 0.0);

}  // namespace hrad::hierarchy
