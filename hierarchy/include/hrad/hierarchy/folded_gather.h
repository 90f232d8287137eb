// A final gather's far links folded into one smooth field per element.
//
// At a display point x the gather (HierarchicalSolver::gatherAt) reads the
// links of x's leaf and of all its ancestors. An ancestor A's links were
// accepted by the oracle because their sources are small and distant seen
// from A, so each link's point factor F_l(x) is a smooth function over A,
// yet the gather evaluates it again at every one of A's display points: at
// 10^4 polygons almost all of its work. Here the links of A whose factor is
// provably smooth over A are summed once, at a tensor grid of Chebyshev
// nodes over A's bounding rectangle in its plane, and every point below A
// evaluates the interpolating polynomial instead (Trefethen, *Approximation
// Theory and Approximation Practice*, 2013, ch. 8 and 15; the idea of
// summing the far field of many sources once per region is Greengard and
// Rokhlin's, 1987).
//
// Where a link folds. The oracle accepts a link of A where A and its source
// are small against their distance, but not so small that one polynomial
// over A is within a tight bound; over A's descendants, each half as large
// every level or two, it soon is. So a link received by A folds into the
// fields of the highest of A's eligible descendants (A included: those
// with at least minLeaves leaves below them, where a field pays back its
// nodes) at which the conditions below hold: a cut of A's subtree, found
// top-down, at most maxDepth levels below A. A point under the cut reads
// the link from its field there; a point under none (its branch ends
// first, or holds fewer leaves, or lies in the plane of the source) evaluates
// the link as before. The decision is a priori, from geometry: the same
// for every point and thread.
//
// The conditions on a link and a rectangle R (an element's bounding one in
// its plane): the link's source s is one-sided (or an
// isotropic cluster), lies wholly on the front side of A's plane with the
// rectangle wholly on the front side of s's plane (so neither factor is
// clipped and the kernel is the smooth cos cos / (pi r^2)), whose largest
// point factor over the rectangle is at most the gather's descendFactor
// unless s is a leaf (so no point opens it into its children), and whose
// interpolation bound below is at most `tolerance` times that largest
// factor. Links whose factor is 0 over all of R (a source wholly below R's
// plane, or R wholly behind a one-sided source's plane, as most of a floor
// is behind the sides of the boxes on it) fold too, exactly: the field adds
// nothing for them and the gather skips them, as it would after computing
// their factor 0. Fully visible links always; partly visible ones only where the
// gather lets some sources take their link's visible fraction rather than
// rays (HierarchicalSolver::gatherAt's maxSampled, sampledShare), and then
// they take it: folded sources are not candidates for the rays, which go to
// the brightest of the others. So that the sources that cast rays in the
// unfolded gather still do, a partly visible link folds at an element only
// where its contribution F B at the centre, grown by the range of its
// distance over the element to the fourth power, is below the
// raySources-th largest at its centre among the partly visible links of
// its path (GatherFoldOptions::raySources).
//
// The bound. Along a line x0 + s t of A's plane (n . t = 0), with u = y - x0,
// r = |u|, the kernel k = (n . u)(ns . (x - y)) / (pi |y - x|^4) has Taylor
// coefficients in s at most (C(k+3,3) + C(k+2,3)) / (pi r^(k+2)): the
// Gegenbauer expansion |u - s t|^-4 = r^-4 sum C_k^(2)(z) (s/r)^k with
// |C_k^(2)| <= C(k+3,3) (as in far_field.h), times the numerator, constant
// in n . u and linear in ns . (x - y). Integrated over s, at distance at
// least r_min from the rectangle, f^(N)/N! <= D_N F_max / r_min^N with
// F_max = A_s / (pi r_min^2) and D_N = C(N+3,3) + C(N+2,3). Interpolation
// at N = degree + 1 Chebyshev nodes on an interval of half-width a errs by
// at most a^N max|f^(N)| / (2^(N-1) N!) (Trefethen 2013, thm 15.1 in its
// real form), so by 2 D_N (a / (2 r_min))^N F_max along each axis, and the
// tensor grid by (1 + Lambda) times that, Lambda <= 1 + (2/pi) ln N the
// Lebesgue constant of the Chebyshev points. An isotropic cluster's point
// factor A c (n . w) / (pi r^2) has D_N = C(N+2,2) (the expansion of
// |u - s t|^-3). A fully visible source's first-moment term
// (source_moments.h) is folded with it; its unclamped form is the kernel's
// derivative along the source, whose coefficients are bounded the same way
// with D_N = 2 C(N+3,3) + C(N+2,3) + 4 (C(N+5,5) + 2 C(N+4,5) + C(N+3,5))
// and scale A_s |M| / (pi r_min^3), and bound() adds that too (the clamp
// that keeps the term within the source's range is assumed inactive, as it
// is for a distant source).
#pragma once

#include <hrad/core/math.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace hrad::hierarchy {
struct HierarchyState;

/// What folds and how finely (FoldedGather).
struct GatherFoldOptions {
    /// A link folds where its interpolation error is bounded by this times
    /// its largest point factor over the element. 0 turns folding off: the
    /// gather is then the unfolded one, bit for bit.
    double tolerance = 1e-3;
    /// Degree per axis of the Chebyshev interpolant ((degree + 1)^2 nodes).
    int degree = 7;
    /// Elements with fewer leaves below them have no field: a field costs
    /// (degree + 1)^2 evaluations per link, paid back only where many
    /// display points lie below it.
    int minLeaves = 8;
    /// The gathers' cap on ray-cast partly visible sources (gatherAt's
    /// maxSampled): a partly visible link folds only where it is dimmer
    /// than the raySources-th brightest partly visible source at the
    /// element's centre, so that the sources that cast rays still do; 0:
    /// partly visible links do not fold.
    int raySources = 0;
    /// The deepest level below its receiver at which a link may fold.
    int maxDepth = 24;
};

/// The folded fields of one final gather: built once (in parallel, each
/// field from its element alone, so the same for any thread count) for
/// the gather's parameters, read by HierarchicalSolver::gatherAt and
/// gatherFactors. Made by HierarchicalSolver::foldedGather.
class FoldedGather {
  public:
    /// The parameters are gatherAt's: `reflectedOnly`, `sourceB`,
    /// `linkFractions` (per link; required where `foldPartial`) and
    /// `descendFactor`. `foldPartial`: partly visible links fold too, with
    /// their visible fraction.
    FoldedGather(const HierarchyState& st, bool reflectedOnly, std::span<const Color> sourceB,
                 std::span<const double> linkFractions, double descendFactor, bool foldPartial,
                 const GatherFoldOptions& opts);

    /// Whether element e has a field (the gather adds it at e's points).
    bool hasField(int e) const { return field_[e] >= 0; }
    /// The links folded into e's field (hasField), ascending: each received
    /// by e or one of its ancestors, which a point below e reads from the
    /// field (no element has a link in two fields on one path).
    std::span<const std::uint32_t> links(int e) const {
        const std::size_t f = std::size_t(field_[e]);
        return {fieldLinks_.data() + fieldLinkOffset_[f],
                fieldLinkOffset_[f + 1] - fieldLinkOffset_[f]};
    }
    /// Of links(e), those the field sums: the first ones. The others have a
    /// factor 0 over all of e (a source below e's plane, or e behind a
    /// one-sided source's plane), which the gather would skip anyway.
    std::span<const std::uint32_t> smoothLinks(int e) const {
        return links(e).first(fieldSmooth_[std::size_t(field_[e])]);
    }
    /// The field of element e (hasField) at point x of it.
    Color at(int e, Vec3 x) const;
    /// What the field stands for at x: the sum over the links folded into
    /// e's field of their exact contributions (as the unfolded gather takes them, with
    /// Lambert's factor), for tests.
    Color exact(int e, Vec3 x) const;
    /// The bound on |at - exact| over e, per channel (see the file comment).
    Color bound(int e) const { return bound_[std::size_t(field_[e])]; }
    /// The links of e (hasField) and of its ancestors that no field on that
    /// path folds, in the order gatherAt visits them (e's own first, then
    /// its parent's, each element's in link order). A point below e whose
    /// deepest field is e's evaluates these, after the links of its leaf
    /// and of the elements up to e, which no field folds; it need not look
    /// at the folded ones at all.
    std::span<const std::uint32_t> unfoldedAbove(int e) const {
        const std::size_t f = std::size_t(field_[e]);
        return {unfolded_.data() + unfoldedOffset_[f],
                unfoldedOffset_[f + 1] - unfoldedOffset_[f]};
    }
    /// The elements with a field.
    std::span<const int> elements() const { return elements_; }
    /// Fields, links that fold somewhere, (link, field) pairs folded,
    /// the unfolded links kept per field (unfoldedAbove), nodes per field,
    /// the largest bound
    /// relative to the field's own largest node value, and the seconds.
    nlohmann::json stats() const;

  private:
    /// out[i] += link l's contribution at xs[i] (unit normal n), as the
    /// unfolded gather takes it with Lambert's factor; F is scratch.
    void addContributions(std::uint32_t l, const Vec3* xs, std::size_t count, Vec3 n, Color* out,
                          std::vector<double>& F) const;

    const HierarchyState& st_;
    bool reflectedOnly_;
    std::span<const Color> sourceB_;
    std::span<const double> linkFractions_;
    int nodes1_ = 0;  ///< degree + 1
    std::vector<int> field_;  ///< per element: its field's index, or -1
    std::vector<std::size_t> fieldLinkOffset_;  ///< per field, CSR into fieldLinks_
    std::vector<std::uint32_t> fieldLinks_;
    std::vector<std::uint32_t> fieldSmooth_;  ///< per field: its links with a factor
    std::vector<std::size_t> unfoldedOffset_;  ///< per field, CSR into unfolded_
    std::vector<std::uint32_t> unfolded_;      ///< per field: unfoldedAbove
    std::vector<int> elements_;           ///< per field: its element
    std::vector<Vec2> lo_, hi_;           ///< per field: its rectangle
    std::vector<Color> coef_;             ///< per field: nodes1^2 Chebyshev coefficients
    std::vector<Color> bound_;            ///< per field
    std::uint64_t linksFolded_ = 0, linksFoldable_ = 0, zeroFolded_ = 0, keptBright_ = 0;
    double maxRelativeBound_ = 0.0, seconds_ = 0.0;
};

}  // namespace hrad::hierarchy
