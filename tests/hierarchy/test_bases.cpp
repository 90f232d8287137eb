// Galerkin bases of the hierarchy (polynomial_basis.h, bases/galerkin_basis.h):
// orthonormality, exact two-scale relations, the furnace at every vertex,
// energy balance and convergence with the degree.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/lagrange_field.h>
#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/lagrange_vtu_reader.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/subdivision.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/hierarchy/polynomial_basis.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

// A quad that is not a parallelogram, a triangle and a pentagon (the kind
// of element a discontinuity mesh's line splits leave), counter-clockwise.
const std::vector<Vec2> kQuad{{0.0, 0.0}, {2.0, 0.1}, {1.7, 1.6}, {-0.2, 1.1}};
const std::vector<Vec2> kTriangle{{0.0, 0.0}, {1.5, 0.3}, {0.4, 1.2}};
const std::vector<Vec2> kPentagon{{0.0, 0.0}, {1.4, -0.2}, {2.1, 0.9}, {1.2, 1.7}, {-0.3, 0.8}};

/// The part of convex `poly` where dot(n, x) <= d (Sutherland-Hodgman).
std::vector<Vec2> clip(const std::vector<Vec2>& poly, Vec2 n, double d) {
    std::vector<Vec2> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
        const double sa = glm::dot(n, a) - d, sb = glm::dot(n, b) - d;
        if (sa <= 0.0) out.push_back(a);
        if ((sa < 0.0) != (sb < 0.0) && sa != 0.0 && sb != 0.0)
            out.push_back(a + (sa / (sa - sb)) * (b - a));
    }
    return out;
}

int activeSize(std::size_t corners, int k) {
    return corners == 4 ? basisSize(k) : (k + 1) * (k + 2) / 2;
}

/// The coefficients of f in the basis of `poly` by a rule far finer than
/// the degree needs.
template <class F>
std::vector<double> project(std::span<const Vec2> poly, int k, const double* G, F f) {
    ElementRule r;
    elementRule(poly, 8, r);
    std::vector<double> c(std::size_t(basisSize(k)), 0.0);
    double phi[kMaxBasisSize];
    for (std::size_t a = 0; a < r.weights.size(); ++a) {
        evaluateBasis(poly, k, G, r.params[a], phi);
        for (int i = 0; i < basisSize(k); ++i)
            c[std::size_t(i)] += r.weights[a] * phi[i] * f(r.points[a]);
    }
    return c;
}

double evaluate(std::span<const Vec2> poly, int k, const double* G, const std::vector<double>& c,
                Vec2 x) {
    double phi[kMaxBasisSize];
    evaluateBasis(poly, k, G, pointToParam(poly, x), phi);
    double s = 0.0;
    for (int i = 0; i < basisSize(k); ++i) s += c[std::size_t(i)] * phi[i];
    return s;
}

/// A polynomial of total degree k with every monomial present.
double testPolynomial(int k, Vec2 x) {
    double v = 0.0;
    for (int a = 0; a <= k; ++a)
        for (int b = 0; a + b <= k; ++b)
            v += (1.0 + a - 0.5 * b) * std::pow(x.x, a) * std::pow(x.y, b);
    return v;
}

/// The children's pull, divided by the parent's area, is the parent's
/// projection `fp`.
void expectPulledIsTheParent(const std::vector<double>& pulled, double area,
                             const std::vector<double>& fp, std::size_t corners, int k) {
    for (std::size_t j = 0; j < fp.size(); ++j)
        EXPECT_NEAR(pulled[j] / area, fp[j], 1e-10)
            << corners << " corners, degree " << k << ", coefficient " << j;
}

/// The signed area of a polygon (shoelace).
double polygonArea(std::span<const Vec2> poly) {
    double a = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 u = poly[i], v = poly[(i + 1) % poly.size()];
        a += 0.5 * (u.x * v.y - u.y * v.x);
    }
    return a;
}

/// Adds a child's share of the pull, area * T^T fc, to `pulled`.
void addPull(std::vector<double>& pulled, double area, const std::vector<double>& T,
             const std::vector<double>& fc, int n) {
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
            pulled[std::size_t(j)] += area * T[std::size_t(i * n + j)] * fc[std::size_t(i)];
}

}  // namespace

TEST(PolynomialBasis, OrthonormalByQuadrature) {
    for (const auto* poly : {&kQuad, &kTriangle, &kPentagon})
        for (int k = 1; k <= 3; ++k) {
            const int n = basisSize(k);
            std::vector<double> G(std::size_t(n * n));
            orthonormalize(*poly, k, G.data());
            ElementRule r;
            elementRule(*poly, 8, r);
            std::vector<double> M(std::size_t(n * n), 0.0);
            double phi[kMaxBasisSize];
            for (std::size_t a = 0; a < r.weights.size(); ++a) {
                evaluateBasis(*poly, k, G.data(), r.params[a], phi);
                for (int i = 0; i < n; ++i)
                    for (int j = 0; j < n; ++j)
                        M[std::size_t(i * n + j)] += r.weights[a] * phi[i] * phi[j];
            }
            const int active = activeSize(poly->size(), k);
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    const double want = (i == j && i < active) ? 1.0 : 0.0;
                    EXPECT_NEAR(M[std::size_t(i * n + j)], want, 1e-12)
                        << poly->size() << " corners, degree " << k << ", (" << i << ", " << j
                        << ")";
                }
            // phi_0 = 1: coefficient 0 is the mean.
            evaluateBasis(*poly, k, G.data(), Vec2(0.1, 0.2), phi);
            EXPECT_NEAR(phi[0], 1.0, 1e-14);
        }
}

TEST(PolynomialBasis, ProjectionReproducesPolynomialsOfItsDegree) {
    // x^a y^b with a + b <= k lies in Q_k of a bilinear quad and in P_k of a
    // triangle or a polygon: its projection is itself.
    for (const auto* poly : {&kQuad, &kTriangle, &kPentagon})
        for (int k = 0; k <= 3; ++k) {
            const int n = basisSize(k);
            std::vector<double> G(std::size_t(n * n));
            orthonormalize(*poly, k, G.data());
            for (int a = 0; a <= k; ++a)
                for (int b = 0; a + b <= k; ++b) {
                    auto f = [&](Vec2 x) { return std::pow(x.x, a) * std::pow(x.y, b); };
                    const std::vector<double> c = project(*poly, k, G.data(), f);
                    for (Vec2 st : {Vec2(0.3, 0.2), Vec2(0.05, 0.7), Vec2(0.5, 0.1)}) {
                        const Vec2 x = paramToPoint(*poly, st);
                        EXPECT_NEAR(evaluate(*poly, k, G.data(), c, x), f(x), 1e-11)
                            << poly->size() << " corners, degree " << k << ", x^" << a << " y^"
                            << b;
                    }
                }
        }
}

TEST(PolynomialBasis, TwoScaleRelationsAreExact) {
    // Push: the parent's polynomial through T is the same function on each
    // child of the regular split. Pull: the children's coefficients projected
    // back give the parent's.
    for (const auto* poly : {&kQuad, &kTriangle})
        for (int k = 1; k <= 3; ++k) {
            const int n = basisSize(k);
            std::vector<double> Gp(std::size_t(n * n));
            orthonormalize(*poly, k, Gp.data());
            auto f = [&](Vec2 x) { return testPolynomial(k, x); };
            const std::vector<double> fp = project(*poly, k, Gp.data(), f);
            const RegularSplit<Vec2> split = regularSplit<Vec2>(*poly);
            std::vector<double> pulled(std::size_t(n), 0.0);
            double area = 0.0;
            for (int c = 0; c < 4; ++c) {
                const std::span<const Vec2> child(split.child[std::size_t(c)].data(), poly->size());
                std::vector<double> Gc(std::size_t(n * n)), T(std::size_t(n * n));
                orthonormalize(child, k, Gc.data());
                twoScale(child, Gc.data(), *poly, Gp.data(), k, T.data());
                std::vector<double> fc(std::size_t(n), 0.0);
                for (int i = 0; i < n; ++i)
                    for (int j = 0; j < n; ++j)
                        fc[std::size_t(i)] += T[std::size_t(i * n + j)] * fp[std::size_t(j)];
                for (Vec2 st : {Vec2(0.3, 0.2), Vec2(0.1, 0.6)}) {
                    const Vec2 x = paramToPoint(child, st);
                    EXPECT_NEAR(evaluate(child, k, Gc.data(), fc, x), f(x), 1e-10)
                        << poly->size() << " corners, degree " << k << ", child " << c;
                }
                const double ac = polygonArea(child);
                area += ac;
                addPull(pulled, ac, T, fc, n);
            }
            expectPulledIsTheParent(pulled, area, fp, poly->size(), k);
        }
}

TEST(PolynomialBasis, TwoScaleRelationsAreExactOnLineSplits) {
    // A P_k element (a polygon, or a quad that a line split made) cut by a
    // line into two convex pieces, as hierarchical-dm's trees split: the
    // parent's polynomial through T is the same function on each piece, and
    // the pieces' coefficients pulled back give the parent's.
    const std::vector<std::pair<const std::vector<Vec2>*, Vec2>> cases{
        {&kPentagon, glm::normalize(Vec2(1.0, 0.4))}, {&kQuad, glm::normalize(Vec2(-0.3, 1.0))}};
    for (const auto& [poly, normal] : cases)
        for (int k = 1; k <= 3; ++k) {
            const int n = basisSize(k);
            const BasisShape ps = BasisShape::Polygon;
            std::vector<double> Gp(std::size_t(n * n));
            orthonormalize(ps, *poly, k, Gp.data());
            auto f = [&](Vec2 x) { return testPolynomial(k, x); };
            // Coefficients by a rule exact for degree 2k.
            auto coefficients = [&](BasisShape sh, std::span<const Vec2> e, const double* G) {
                ElementRule r;
                elementRule(sh, e, k + 1, r);
                std::vector<double> c(std::size_t(n), 0.0);
                double phi[kMaxBasisSize];
                for (std::size_t a = 0; a < r.weights.size(); ++a) {
                    evaluateBasis(sh, k, G, r.params[a], phi);
                    for (int i = 0; i < n; ++i)
                        c[std::size_t(i)] += r.weights[a] * phi[i] * f(r.points[a]);
                }
                return c;
            };
            const std::vector<double> fp = coefficients(ps, *poly, Gp.data());
            Vec2 mid(0.0);
            for (const Vec2& x : *poly) mid += x / double(poly->size());
            const double d = glm::dot(normal, mid) + 0.1;
            std::vector<double> pulled(std::size_t(n), 0.0);
            double area = 0.0;
            for (const std::vector<Vec2>& child :
                 {clip(*poly, normal, d), clip(*poly, -normal, -d)}) {
                ASSERT_GE(child.size(), 3u);
                const BasisShape cs =
                    child.size() == 3 ? BasisShape::Triangle : BasisShape::Polygon;
                std::vector<double> Gc(std::size_t(n * n)), T(std::size_t(n * n));
                orthonormalize(cs, child, k, Gc.data());
                twoScale(cs, child, Gc.data(), ps, *poly, Gp.data(), k, T.data());
                std::vector<double> fc(std::size_t(n), 0.0);
                for (int i = 0; i < n; ++i)
                    for (int j = 0; j < n; ++j)
                        fc[std::size_t(i)] += T[std::size_t(i * n + j)] * fp[std::size_t(j)];
                double phi[kMaxBasisSize];
                for (const Vec2& x : {child[0] * 0.6 + child[1] * 0.3 + child[2] * 0.1,
                                      child[1] * 0.2 + child[2] * 0.7 + child[0] * 0.1}) {
                    evaluateBasis(cs, k, Gc.data(), pointToParam(cs, child, x), phi);
                    double v = 0.0;
                    for (int i = 0; i < n; ++i) v += fc[std::size_t(i)] * phi[i];
                    EXPECT_NEAR(v, f(x), 1e-10) << poly->size() << " corners, degree " << k;
                }
                const double ac = polygonArea(child);
                area += ac;
                addPull(pulled, ac, T, fc, n);
            }
            expectPulledIsTheParent(pulled, area, fp, poly->size(), k);
        }
}

TEST(PolynomialBasis, ParseNames) {
    for (const char* name : {"constant", "linear", "quadratic", "cubic"})
        EXPECT_EQ(toString(parseElementBasis(name)), name);
    EXPECT_THROW(parseElementBasis("quartic"), Error);
}

namespace {

HierarchicalOptions coarse(ElementBasis b) {
    HierarchicalOptions o;
    o.basis = b;
    o.boundsEpsilon = 2e-4;
    o.minAreaRelative = 2e-4;
    return o;
}

}  // namespace

class BasisTest : public ::testing::TestWithParam<ElementBasis> {};

TEST_P(BasisTest, FurnaceIsExactInTheMeanAndBalancesEnergy) {
    // B = E / (1 - rho) everywhere. Links carry power both ways through
    // reciprocal form factors (and transposed blocks, but for near pairs,
    // whose blocks are reciprocal to their rules' accuracy), so the discrete
    // balance holds and the mean radiosity is the exact one up to the links'
    // form factors summing to one.
    const Color rho(0.5, 0.3, 0.8);
    const Scene scene = furnaceScene(1.0, rho, Color(1.0 / kPi));
    const Visibility vis(scene);
    HierarchicalSolver solver(scene, vis, coarse(GetParam()));
    solver.run();
    const Color exact = Color(1.0) / (Color(1.0) - rho);
    const ElementTree& t = solver.elements();
    Color mean(0.0);
    double area = 0.0;
    for (int e : t.leaves()) {
        mean += t.area(e) * solver.radiosity()[e];
        area += t.area(e);
    }
    mean /= area;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], exact[c], 0.01 * exact[c]) << c;
    const MeshSolution m = solver.meshSolution();
    ASSERT_EQ(m.vertexRadiosity.size(), m.vertices.size());
    double worst = 0.0;
    for (const Color& b : m.vertexRadiosity)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(b[c] / exact[c] - 1.0));
    std::printf("[ furnace %s ] mean %.2e, worst vertex %.2e\n",
                std::string(toString(GetParam())).c_str(), mean[0] / exact[0] - 1.0, worst);
    const nlohmann::json st = solver.stats();
    EXPECT_LT(st["energy_balance"]["relative_imbalance"].get<double>(), 1e-5);
}

TEST_P(BasisTest, FurnaceFieldIsUniformUpToItsCreases) {
    // The basis's own field (mesh_ho.vtu's nodes) in the unit furnace at the
    // default settings, B = 2 everywhere. A receiver's slopes cancel only if
    // it sees all of its sources' point factors at the same points: when
    // the larger element of an adjacent pair took the transpose of the
    // smaller's block, its basis functions were read by their means over a
    // few cells, across which a crease's kernel varies by the same ratio at
    // every level, and the nodes on the cube's edges were 7-11% off however
    // fine the refinement (galerkin.cpp, isNear). A linear basis still
    // overshoots there: each level's links leave a bump of width one
    // element at the crease, which a linear projection cannot follow (the
    // README's Galerkin section); away from the edges it is uniform too.
    const Scene scene = builtinScene("furnace");
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.basis = GetParam();
    // The cubic basis at a looser epsilon, to keep the test short: the
    // crease's error is the same at every level.
    if (o.basis == ElementBasis::Cubic) o.boundsEpsilon = 1e-4;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const LagrangeMesh m = solver.lagrangeMesh();
    const DataArray* B = nullptr;
    for (const DataArray& a : m.pointData)
        if (a.name == "radiosity") B = &a;
    ASSERT_TRUE(B);
    double edge = 0.0, inside = 0.0;
    for (std::size_t v = 0; v < m.points.size(); ++v) {
        // Distance to the nearest edge of the cube: the second smallest
        // distance to a face.
        double d[3];
        for (int a = 0; a < 3; ++a) d[a] = std::min(m.points[v][a], 1.0 - m.points[v][a]);
        std::sort(d, d + 3);
        const double dev = std::abs(B->values[3 * v] / 2.0 - 1.0);
        (d[1] > 0.1 ? inside : edge) = std::max(d[1] > 0.1 ? inside : edge, dev);
    }
    std::printf("[ furnace %s ] basis field: worst node %.4f within 0.1 of an edge, %.4f beyond\n",
                std::string(toString(GetParam())).c_str(), edge, inside);
    EXPECT_LT(inside, 0.02);
    if (GetParam() != ElementBasis::Linear) EXPECT_LT(edge, 0.03);
}

TEST_P(BasisTest, FurnishedRoomInitialLinksConvergeAndBalanceEnergy) {
    // Small elements standing on large ones: books on their shelves against
    // a 4 m wall, a book's face 5 cm from the shelf's side. A block
    // integrated on the large receiver's few points, and the small one's
    // taken from it by reciprocity (A_large / A_small times its transpose),
    // multiplied that rule's error by the area ratio, and the initial links'
    // solve diverged for every non-constant basis. Each block is integrated
    // on the smaller receiver (galerkin.cpp).
    const Scene scene =
        loadSceneSource(std::string(HRAD_SCENES) + "/furnished_room.toml").scene;
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.basis = GetParam();
    o.maxPasses = 1;
    o.finalGather = false;
    HierarchicalSolver solver(scene, vis, o);
    ASSERT_NO_THROW(solver.run());
    const nlohmann::json st = solver.stats();
    EXPECT_LT(st["energy_balance"]["relative_imbalance"].get<double>(), 1e-5);
    // B = E + rho H with H at most the largest B: no leaf's mean above
    // E_max / (1 - rho_max), none below 0 beyond rounding.
    double exitance = 0.0, rho = 0.0;
    for (const Material& m : scene.materials) {
        exitance = std::max(exitance, maxComponent(m.exitance()));
        rho = std::max(rho, maxComponent(m.reflectance));
    }
    const double most = exitance / (1.0 - rho);
    double lo = 0.0, hi = 0.0;
    for (int e : solver.elements().leaves()) {
        const Color b = solver.radiosity()[e];
        lo = std::min(lo, std::min({b.x, b.y, b.z}));
        hi = std::max(hi, maxComponent(b));
    }
    std::printf("[ %s ] leaf means in [%.3g, %.3g], bound %.3g\n",
                std::string(toString(GetParam())).c_str(), lo, hi, most);
    EXPECT_GE(lo, -1e-6 * most);
    EXPECT_LE(hi, most);
}

INSTANTIATE_TEST_SUITE_P(EveryGalerkinBasis, BasisTest,
                         ::testing::Values(ElementBasis::Linear, ElementBasis::Quadratic,
                                           ElementBasis::Cubic),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(LagrangeOutput, MeshHoVtuHoldsEachLeafsPolynomial) {
    // mesh_ho.vtu as VTK reads it back: Lagrange quads and triangles of the
    // basis's degree, and on each the interpolant of the nodes has the leaf's
    // mean radiosity (coefficient 0 of its basis) as its area mean.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.basis = ElementBasis::Linear;
    o.boundsEpsilon = 4e-4;
    // Quads and their regular quarters only, one Lagrange cell each: no
    // polygons from the contact lines (those become fans of triangles).
    o.contactSplit = false;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const std::filesystem::path file =
        std::filesystem::path(::testing::TempDir()) / "hrad_mesh_ho_test.vtu";
    writeLagrangeVtu(file, solver.lagrangeMesh());
    const LagrangeMesh m = readLagrangeVtu(file);
    std::filesystem::remove(file);
    EXPECT_EQ(m.degree, 1);
    ASSERT_EQ(m.cellCount(), solver.elements().leaves().size());
    const DataArray* B = nullptr;
    const DataArray* id = nullptr;
    for (const DataArray& a : m.pointData)
        if (a.name == "radiosity") B = &a;
    for (const DataArray& a : m.cellData)
        if (a.name == "element_id") id = &a;
    ASSERT_TRUE(B && id);
    ASSERT_EQ(B->components, 3);
    double worst = 0.0;
    for (std::size_t c = 0; c < m.cellCount(); ++c) {
        const std::uint32_t* v = m.connectivity.data() + m.offsets[c];
        const Color want = solver.radiosity()[std::size_t(id->values[c])];
        if (!m.quad[c]) {
            // A linear triangle's mean is the mean of its corners.
            ASSERT_EQ(m.offsets[c + 1] - m.offsets[c], 3u);
            for (int ch = 0; ch < 3; ++ch) {
                double mean = 0.0;
                for (int k = 0; k < 3; ++k)
                    mean += B->values[std::size_t(v[k]) * 3 + std::size_t(ch)] / 3.0;
                worst = std::max(worst, std::abs(mean - want[ch]) / (want[ch] + 1e-3));
            }
            continue;
        }
        ASSERT_EQ(m.offsets[c + 1] - m.offsets[c], 4u);
        const Vec3 p[4] = {m.points[v[0]], m.points[v[1]], m.points[v[2]], m.points[v[3]]};
        // 2 x 2 Gauss on the bilinear map: exact for the product of a
        // bilinear field and the bilinear Jacobian.
        double num[3] = {0, 0, 0}, den = 0.0;
        const double g = 1.0 / std::sqrt(3.0);
        for (const double s : {-g, g})
            for (const double t : {-g, g}) {
                const double N[4] = {(1 - s) * (1 - t) / 4, (1 + s) * (1 - t) / 4,
                                     (1 + s) * (1 + t) / 4, (1 - s) * (1 + t) / 4};
                const Vec3 ds = 0.25 * ((1 - t) * (p[1] - p[0]) + (1 + t) * (p[2] - p[3]));
                const Vec3 dt = 0.25 * ((1 - s) * (p[3] - p[0]) + (1 + s) * (p[2] - p[1]));
                const double J = glm::length(glm::cross(ds, dt));
                den += J;
                for (int k = 0; k < 4; ++k)
                    for (int ch = 0; ch < 3; ++ch)
                        num[ch] += J * N[k] * B->values[std::size_t(v[k]) * 3 + std::size_t(ch)];
            }
        for (int ch = 0; ch < 3; ++ch)
            worst = std::max(worst, std::abs(num[ch] / den - want[ch]) / (want[ch] + 1e-3));
    }
    // The file stores single-precision floats.
    EXPECT_LT(worst, 1e-5);
}

namespace {

// The mean of `f` over patch p's polygon: centroids of an n x n split of
// each triangle of its fan.
double patchMean(const Scene& scene, int p, const LagrangeField& f, int n) {
    const std::vector<Vec2>& poly = scene.patches[std::size_t(p)].local;
    double sum = 0.0, area = 0.0;
    for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
        const Vec2 a = poly[0], e1 = (poly[i] - a) / double(n), e2 = (poly[i + 1] - a) / double(n);
        const double w = 0.5 * std::abs(e1.x * e2.y - e1.y * e2.x);
        for (int b = 0; b < n; ++b)
            for (int c = 0; c + b < n; ++c) {
                const Vec2 o = a + double(c) * e1 + double(b) * e2;
                sum += w * f.radiosity(p, o + (e1 + e2) / 3.0)->x;
                area += w;
                if (c + b + 1 < n) {
                    sum += w * f.radiosity(p, o + (2.0 * (e1 + e2)) / 3.0)->x;
                    area += w;
                }
            }
    }
    return sum / area;
}

}  // namespace

TEST(LagrangeOutput, CoarserCutsHoldThePulledField) {
    // The cut of the trees at depth 0 holds the leaves' field projected onto
    // each patch root's basis, so its mean over the patch is the leaves'
    // mean. The floor under the blocks, cut off by the contact split, is
    // hidden; no cell of any cut reaches above an element that holds hidden
    // area, since its projection would average that black area into the lit
    // floor beside it, which is all that is seen of it (a quadratic cut at
    // depth 2 of the Cornell box was then 4 times further from the path-traced
    // image than without the split, 1.2% against 0.3%). The floor's cells are
    // the contact split's pieces, and their exposed-area mean is the leaves'.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.basis = ElementBasis::Quadratic;
    o.boundsEpsilon = 1e-3;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const std::vector<LagrangeMesh> cuts = solver.coarserLagrangeMeshes();
    ASSERT_GE(cuts.size(), 2u);
    EXPECT_EQ(cuts[0].degree, 2);
    const LagrangeField root(scene, cuts[0]);
    const ElementTree& t = solver.elements();
    const std::span<const double> exposed = solver.exposedAreas();
    ASSERT_EQ(exposed.size(), solver.radiosity().size());
    std::vector<double> num(scene.patches.size(), 0.0), den(scene.patches.size(), 0.0);
    int hidden = 0;
    for (int e : t.leaves()) {
        const double w = exposed[std::size_t(e)];
        hidden += w == 0.0;
        num[std::size_t(t.patch(e))] += w * solver.radiosity()[std::size_t(e)].x;
        den[std::size_t(t.patch(e))] += w;
    }
    EXPECT_GT(hidden, 0);  // the floor under the blocks
    auto elementsOf = [](const LagrangeMesh& m) {
        for (const DataArray& a : m.cellData)
            if (a.name == "element_id") return a.values;
        ADD_FAILURE() << "no element_id";
        return std::vector<double>{};
    };
    // Each cut's elements, once each (a polygon's fan has several cells).
    std::vector<std::vector<int>> cutElements;
    for (const LagrangeMesh& m : cuts) {
        std::vector<int> es;
        for (double v : elementsOf(m))
            if (es.empty() || es.back() != int(v)) es.push_back(int(v));
        for (int e : es)
            EXPECT_TRUE(t.isLeaf(e) || exposed[std::size_t(e)] == t.area(e))
                << "element " << e << " of patch " << t.patch(e);
        cutElements.push_back(std::move(es));
    }
    std::vector<double> cutNum(scene.patches.size(), 0.0), cutDen(scene.patches.size(), 0.0);
    std::vector<int> cells(scene.patches.size(), 0);
    for (int e : cutElements[0]) {
        const std::size_t p = std::size_t(t.patch(e));
        cutNum[p] += exposed[std::size_t(e)] * solver.radiosity()[std::size_t(e)].x;
        cutDen[p] += exposed[std::size_t(e)];
        ++cells[p];
    }
    double worst = 0.0;
    int split = 0;
    for (std::size_t p = 0; p < scene.patches.size(); ++p) {
        ASSERT_TRUE(root.covers(int(p)));
        const double leaves = num[p] / den[p];
        // A patch with nothing hidden is its root's cell: the field's mean.
        const bool whole = cells[p] == 1;
        const double mean = whole ? patchMean(scene, int(p), root, 60) : cutNum[p] / cutDen[p];
        split += !whole;
        worst = std::max(worst, std::abs(mean - leaves) / std::max(leaves, 1e-3));
    }
    EXPECT_GE(split, 1);  // the floor
    EXPECT_LT(worst, 1e-3);
    // Deeper cuts have more cells, up to the leaves'.
    for (std::size_t d = 1; d < cuts.size(); ++d)
        EXPECT_GE(cuts[d].cellCount(), cuts[d - 1].cellCount());
    EXPECT_LE(cuts.back().cellCount(), solver.lagrangeMesh().cellCount());
}

TEST(LagrangeOutput, CoarserCutsOnlyWhenAsked) {
    // The cuts are candidates of `--display auto` alone; without
    // coarserCuts the result holds none, and the solution is the same.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.basis = ElementBasis::Linear;
    o.boundsEpsilon = 1e-3;
    const HierarchicalResult plain = solveHierarchicalWithLinks(scene, vis, o);
    o.coarserCuts = true;
    const HierarchicalResult withCuts = solveHierarchicalWithLinks(scene, vis, o);
    EXPECT_TRUE(plain.coarserHighOrder.empty());
    EXPECT_FALSE(withCuts.coarserHighOrder.empty());
    EXPECT_GT(plain.highOrder.cellCount(), 0u);
    ASSERT_EQ(plain.solution.radiosity.size(), withCuts.solution.radiosity.size());
    for (std::size_t e = 0; e < plain.solution.radiosity.size(); ++e)
        ASSERT_EQ(plain.solution.radiosity[e], withCuts.solution.radiosity[e]) << e;
}
