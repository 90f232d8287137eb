// The link quadrature's order against the size-to-distance ratio: how far
// from the source a receiver cell must be for the base rule (corners and
// centre) to meet the quadrature tolerance, measured against a high-order
// reference on random source/receiver pairs. elementFormFactor stops
// splitting a cell whose distance to the source exceeds tol^(-1/4) times
// its radius (Integrator::isFar); that is right if the base rule's error
// is at most ratio^-4.
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>
#include <hrad/core/segment_distance.h>
#include <hrad/hierarchy/element_form_factor.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

using Poly = std::vector<Vec3>;

Vec3 randomUnit(Rng& rng) {
    for (;;) {
        const Vec3 v(2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1);
        const double l = glm::length(v);
        if (l > 0.1 && l <= 1.0) return v / l;
    }
}

/// A random convex quad about c of radius r in the plane of normal n,
/// counter-clockwise about n; jitter 0 gives a square.
Poly randomQuad(Rng& rng, Vec3 c, double r, Vec3 n, double jitter = 0.6) {
    const Vec3 t =
        glm::normalize(glm::cross(n, std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
    const Vec3 b = glm::cross(n, t);
    Poly p;
    const double a0 = 2 * kPi * rng.uniform();
    for (int i = 0; i < 4; ++i) {
        const double a = a0 + 2 * kPi * (i + jitter * (rng.uniform() - 0.5)) / 4;
        p.push_back(c + r * (std::cos(a) * t + std::sin(a) * b));
    }
    return p;
}

/// Distance from x to the convex polygon p (unit normal n).
double polygonDistance(Vec3 x, const Poly& p, Vec3 n) {
    const double h = glm::dot(x - p[0], n);
    const Vec3 q = x - h * n;
    bool inside = true;
    double best = kInf;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3 a = p[i], b = p[(i + 1) % p.size()];
        if (glm::dot(glm::cross(b - a, q - a), n) < 0.0) inside = false;
        best = std::min(best, segmentDistance(x, a, b));
    }
    return inside ? std::abs(h) : best;
}

/// The base rule's worst relative error over 200 receiver quads (squares
/// for jitter 0, irregular convex quads else) of radius 0.1 to 3, relative
/// to a random quad source of radius 1, at `ratio` times their radius from
/// it, facing it at random angles.
double worstBaseRuleError(Rng& rng, double ratio, double jitter) {
    double worst = 0.0;
    int n = 0;
    while (n < 200) {
        const Vec3 ns = randomUnit(rng);
        const Poly S = randomQuad(rng, Vec3(0.0), 1.0, ns);
        const Vec3 dir = glm::normalize(randomUnit(rng) + 1.2 * ns);
        const double rr = std::pow(10.0, -1.0 + 1.5 * rng.uniform());
        // The cell's centre at distance ratio * its radius from S.
        Vec3 c = dir;
        const Vec3 nr = -glm::normalize(randomUnit(rng) * 0.8 + dir);
        Poly R = randomQuad(rng, Vec3(0.0), rr, nr, jitter);
        double radius = 0.0;
        for (const Vec3& v : R) radius = std::max(radius, glm::length(v));
        double lo = 0.0, hi = 100.0;
        for (int it = 0; it < 60; ++it) {
            const double m = 0.5 * (lo + hi);
            (polygonDistance(m * dir, S, ns) < ratio * radius ? lo : hi) = m;
        }
        c = hi * dir;
        for (Vec3& v : R) v += c;
        // Both in front of each other, the source wholly above the
        // receiver's tangent plane and the receiver above the source's.
        bool ok = true;
        for (const Vec3& v : R) ok = ok && glm::dot(v - S[0], ns) > 0.0;
        for (const Vec3& v : S) ok = ok && glm::dot(v - R[0], nr) > 0.0;
        if (!ok) continue;
        const double base = elementFormFactor(R, nr, S, ns, 1.0, 0).mean;
        const double ref = elementFormFactor(R, nr, S, ns, 1e-10, 6).mean;
        if (!(ref > 0.0)) continue;
        worst = std::max(worst, std::abs(base - ref) / ref);
        ++n;
    }
    return worst;
}

}  // namespace

TEST(QuadratureOrder, BaseRuleOnSquaresIsWithinTheFourthPowerOfTheDistanceRatio) {
    Rng rng(7);
    const double ratios[] = {2, 3, 4, 5, 6, 8, 10, 14};
    for (double ratio : ratios) {
        const double worst = worstBaseRuleError(rng, ratio, 0.0);
        std::printf(
            "[ order ] ratio %5.1f: base rule worst relative error %.3e (x ratio^4 = %.3f)\n",
            ratio, worst, worst * std::pow(ratio, 4));
        // Measured 0.53 to 0.95 times ratio^-4 on squares.
        EXPECT_LE(worst, std::pow(ratio, -4.0)) << "ratio " << ratio;
    }
}

TEST(QuadratureOrder, BaseRuleOnIrregularQuadsIsExactForLinearVariation) {
    // Centred on the vertex mean, the rule was first-order on quads that
    // are not parallelograms: 1.9% error at ratio 10 (isFar's threshold for
    // the default tolerance). Centred to be exact for linear functions its
    // error falls at least as ratio^-2 (measured 0.03 to 0.07 times it).
    Rng rng(11);
    const double ratios[] = {4, 10, 30};
    for (double ratio : ratios) {
        const double worst = worstBaseRuleError(rng, ratio, 0.6);
        std::printf(
            "[ order ] irregular, ratio %5.1f: base rule worst relative error %.3e (x ratio^2 = "
            "%.3f)\n",
            ratio, worst, worst * ratio * ratio);
        EXPECT_LE(worst, 0.15 * std::pow(ratio, -2.0)) << "ratio " << ratio;
    }
}
