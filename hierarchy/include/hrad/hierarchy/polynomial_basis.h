// Orthonormal polynomial bases on the hierarchy's elements, for Galerkin
// radiosity (Zatz 1993; Gortler, Schroder, Cohen and Hanrahan 1993 for the
// hierarchical view). Pure geometry in a patch's 2D frame, no solver state.
//   - Quads: tensor products of Legendre polynomials of degree <= k in each
//     of the element's bilinear parameters (s, t) in [-1, 1]^2 (the space
//     Q_k, (k+1)^2 functions), made orthonormal for the element's own area
//     measure by a Cholesky factor of their Gram matrix (the identity on a
//     parallelogram, where the Legendre products already are).
//   - Triangles: the orthonormal basis of P_k (total degree <= k,
//     (k+1)(k+2)/2 functions) on the reference triangle s, t >= 0, s + t <= 1,
//     from Gram-Schmidt of the monomials in graded order: the space of
//     Dubiner's (1991) and Koornwinder's (1975) bases, orthonormal by
//     construction. A triangle is an affine image of the reference, so the
//     basis is orthonormal on every triangle as it is.
//   - Other convex polygons, and quads that are not a bilinear quarter of a
//     tensor-basis quad (the line splits of the discontinuity mesh): the
//     orthonormal basis of P_k in the polygon's whitened frame (its area
//     centroid and the Cholesky factor of its second moments), Gram-Schmidt
//     by a triangle-fan Gauss rule that integrates polynomials exactly.
//     P_k restricted to any convex piece is P_k of the piece, so a line
//     split's two-scale relation is exact too.
// Normalisation: (1/A) int_e phi_i phi_j dA = delta_ij and phi_0 = 1, so a
// function's coefficient 0 is its mean. Every function has basisSize(k)
// slots; a triangle's or polygon's unused ones are identically zero.
//
// The regular split of the element tree (four bilinear quarters of a quad,
// edge midpoints of a triangle) maps each child onto part of its parent by an
// affine map of the parameters, so Q_k (P_k) restricted to a child is Q_k
// (P_k) of the child: the two-scale relation twoScale() is exact. So it is
// from any P_k element to its children; from a tensor quad to a P_k child (a
// line split of a quad) it is the L2 projection, which keeps the mean.
#pragma once

#include <hrad/core/math.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hrad::hierarchy {

/// Polynomial degree of the radiosity basis of hierarchical radiosity.
enum class ElementBasis { Constant = 0, Linear = 1, Quadratic = 2, Cubic = 3 };

std::string_view toString(ElementBasis b);
/// "constant", "linear", "quadratic" or "cubic"; throws Error naming them.
ElementBasis parseElementBasis(std::string_view name);
/// The parser as option fields read it (core/option_fields.h).
inline void fromString(std::string_view s, ElementBasis& b) {
    b = parseElementBasis(s);
}

/// Which basis an element carries: Legendre products through the bilinear
/// map (Tensor), P_k on the reference triangle (Triangle), or P_k in the
/// whitened frame of a convex polygon (Polygon).
enum class BasisShape : std::uint8_t { Tensor, Triangle, Polygon };
/// The shape an element of the input takes by its corner count: Tensor for
/// 4, Triangle for 3, Polygon otherwise. Elements of a tree take
/// HierarchyState::basisShape (a line-split quad is a Polygon).
inline BasisShape shapeOf(std::span<const Vec2> poly) {
    return poly.size() == 4   ? BasisShape::Tensor
           : poly.size() == 3 ? BasisShape::Triangle
                              : BasisShape::Polygon;
}

/// Most functions of any basis: (3 + 1)^2, the cubic one on quads.
inline constexpr int kMaxBasisSize = 16;

/// Slots of a degree-k basis: (k + 1)^2.
constexpr int basisSize(int degree) {
    return (degree + 1) * (degree + 1);
}

/// The element's parameter map: bilinear from [-1, 1]^2 for a Tensor quad
/// (corner i at (-1,-1), (1,-1), (1,1), (-1,1)), affine from the reference
/// triangle for a Triangle (corners at (0,0), (1,0), (0,1)), and for a
/// Polygon x = c + L st with c its area centroid and L L^T its covariance
/// (the parameters of its points have mean 0 and covariance I).
Vec2 paramToPoint(BasisShape shape, std::span<const Vec2> poly, Vec2 st);
/// Its inverse (Newton for a quad; exact otherwise). Points outside the
/// element map outside the parameter domain.
Vec2 pointToParam(BasisShape shape, std::span<const Vec2> poly, Vec2 x);
inline Vec2 paramToPoint(std::span<const Vec2> poly, Vec2 st) {
    return paramToPoint(shapeOf(poly), poly, st);
}
inline Vec2 pointToParam(std::span<const Vec2> poly, Vec2 x) {
    return pointToParam(shapeOf(poly), poly, x);
}

/// A quadrature rule on an element: parameters, points in the patch frame
/// and weights that sum to 1 (the area measure over A). Quads: m x m
/// Gauss-Legendre through the bilinear map; triangles: m x m collapsed
/// (Duffy) Gauss; polygons: that rule on each triangle of the fan from
/// corner 0. The triangle rules integrate polynomials of degree 2m - 2
/// exactly (over the area measure).
struct ElementRule {
    std::vector<Vec2> params, points;
    std::vector<double> weights;
};
void elementRule(BasisShape shape, std::span<const Vec2> poly, int m, ElementRule& out);
inline void elementRule(std::span<const Vec2> poly, int m, ElementRule& out) {
    elementRule(shapeOf(poly), poly, m, out);
}

/// The orthonormal basis of degree `degree` on element `poly`:
/// phi_i = sum_j G[i * n + j] psi_j, with psi the reference functions of the
/// shape (Legendre products, or the reference triangle's orthonormal basis),
/// n = basisSize(degree). `G` holds n * n values.
void orthonormalize(BasisShape shape, std::span<const Vec2> poly, int degree, double* G);
inline void orthonormalize(std::span<const Vec2> poly, int degree, double* G) {
    orthonormalize(shapeOf(poly), poly, degree, G);
}

/// The basis functions of element `poly` (with its G) at parameter `st`;
/// writes basisSize(degree) values.
void evaluateBasis(BasisShape shape, int degree, const double* G, Vec2 st, double* out);
inline void evaluateBasis(std::span<const Vec2> poly, int degree, const double* G, Vec2 st,
                          double* out) {
    evaluateBasis(shapeOf(poly), degree, G, st, out);
}

/// The two-scale relation of a child and its parent: T[i * n + j] =
/// (1/A_c) int_c phi^c_i phi^p_j dA. A function f = sum_j f_j phi^p_j of
/// the parent is sum_i (sum_j T_ij f_j) phi^c_i on the child (exactly); the
/// parent's projection of children's functions is f^p_j = sum_c (A_c / A_p)
/// sum_i T^c_ij f^c_i.
void twoScale(BasisShape childShape, std::span<const Vec2> child, const double* Gc,
              BasisShape parentShape, std::span<const Vec2> parent, const double* Gp, int degree,
              double* T);
inline void twoScale(std::span<const Vec2> child, const double* Gc, std::span<const Vec2> parent,
                     const double* Gp, int degree, double* T) {
    twoScale(shapeOf(child), child, Gc, shapeOf(parent), parent, Gp, degree, T);
}

}  // namespace hrad::hierarchy
