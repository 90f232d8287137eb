#include <hrad/core/error.h>
#include <hrad/core/far_field.h>
#include <hrad/core/lambert_kernel.h>
#include <hrad/core/polygon.h>
#include <hrad/core/segment_distance.h>
#include <hrad/hierarchy/element_form_factor.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace hrad::hierarchy {

namespace {

inline Vec3 unitOrZero(Vec3 v) {
    const double l = glm::length(v);
    return l > 0.0 ? v / l : Vec3(0.0);
}

struct Integrator {
    std::span<const Vec3> S;
    LambertSource src;
    Vec3 ns, nr, s0;
    Vec3 away;       ///< in the receiver's plane, towards the front of the source
    double awayDot;  ///< dot(away, ns)
    double nudge;
    double tolPerSqrtArea = 0.0;
    int maxDepth;
    double lo = kInf, hi = -kInf;
    int evals = 0;
    double err = 0.0;  ///< estimated absolute error of the integral (area times F)
    /// The part of err from cells where maxDepth stopped the splitting with
    /// the estimate above the cell's tolerance.
    double unmet = 0.0;
    Vec3 sc{0.0};     ///< the source's vertex mean
    double sr = 0.0;  ///< the source's radius about sc
    /// The source's vertices in the receiver's plane (within `nudge` of it),
    /// at most LambertSource::kMaxVertices: where one lies on a cell but not
    /// at its corners, F is discontinuous inside the cell (singularAt).
    Vec3 touch[LambertSource::kMaxVertices];
    int touchCount = 0;

    /// Does a source vertex that touches the receiver's plane lie in the
    /// closed cell v[0..k) (within `nudge`), away from the cell's corners?
    /// There F(x) jumps: along the receiver's edge it tends to 1/2 on the
    /// side where the source's edge lies on that edge, and is smooth and
    /// smaller on the other. Two levels of a cell holding the jump's end
    /// can agree by chance (a furnished-room link, the source's corner a
    /// fifth of the way along the receiver's edge: an error 1.8 times the
    /// estimate at tolerance 1e-3); at a corner of the cell the cells stay
    /// self-similar about the point and the difference of levels holds.
    bool singularAt(const Vec3* v, int k) const {
        for (int t = 0; t < touchCount; ++t) {
            const Vec3 p = touch[t];
            bool inside = true, corner = false;
            for (int i = 0; i < k && inside; ++i) {
                const Vec3 a = v[i], b = v[(i + 1) % k];
                if (glm::length(p - a) <= nudge) corner = true;
                const Vec3 e = b - a;
                const double len = glm::length(e);
                // Signed distance of p to the edge's line, inwards positive.
                if (len > 0.0 && glm::dot(glm::cross(e, p - a), nr) < -nudge * len) inside = false;
            }
            if (inside && !corner) return true;
        }
        return false;
    }
    /// The far-field form (far_field.h) where its bound is within farTol
    /// (0: Lambert's formula everywhere), and the largest bound it took.
    FarFieldSource far{};
    FarFieldEvaluator farEval{};
    double farTol = 0.0;
    double farMax = 0.0;

    /// F at points p[0..m) into out, the points nudged off the source's plane;
    /// then, in the same batch, at the `extra` points as they are.
    void f(const Vec3* p, int m, double* out, std::span<const Vec3> extra = {},
           double* extraOut = nullptr) {
        Vec3 q[16];
        double fq[16];
        for (int i = 0; i < m; ++i) {
            q[i] = p[i];
            const double h = glm::dot(p[i] - s0, ns);
            if (std::abs(h) < nudge && awayDot > 0.0) q[i] += ((nudge - h) / awayDot) * away;
        }
        const int ne = int(extra.size());
        if (m + ne == 0) return;
        HRAD_ASSERT(m + ne <= 16, "{} points in one batch", m + ne);
        for (int i = 0; i < ne; ++i) q[m + i] = extra[std::size_t(i)];
        if (!(farTol > 0.0)) {
            lambertFormFactors(src, q, std::size_t(m + ne), nr, fq);
        } else {
            // The rule's points the far field takes; the others and the
            // extra points (always Lambert's) in one batch.
            Vec3 rest[16];
            int at[16], nrest = 0;
            for (int i = 0; i < m + ne; ++i) {
                double b = 0.0;
                if (i < m && farEval(q[i], fq[i], &b)) {
                    farMax = std::max(farMax, b);
                    continue;
                }
                rest[nrest] = q[i];
                at[nrest++] = i;
            }
            double fr[16];
            if (nrest > 0) lambertFormFactors(src, rest, std::size_t(nrest), nr, fr);
            for (int j = 0; j < nrest; ++j) fq[at[j]] = fr[j];
        }
        for (int i = 0; i < m; ++i) out[i] = fq[i];
        for (int i = 0; i < ne; ++i) extraOut[i] = fq[m + i];
        evals += ne;
        for (int i = 0; i < m; ++i) {
            lo = std::min(lo, out[i]);
            hi = std::max(hi, out[i]);
        }
        evals += m;
    }
    double f(Vec3 p) {
        double v;
        f(&p, 1, &v);
        return v;
    }

    /// Smooth over the cell: far from the source compared with its size and
    /// not straddling the source's plane (where the one-sided kernel kinks).
    /// Then `ratio` is the cell's radius over its distance to the source
    /// and `tilt` = (h_max - h_min) / (h_max + h_min) for the heights h of
    /// its corners above the source's plane (in [0, 1)).
    bool isFar(const Vec3* v, int k, double& ratio, double& tilt) const {
        Vec3 c(0.0);
        for (int i = 0; i < k; ++i) c += v[i];
        c /= double(k);
        // The largest distance as the root of the largest square: the
        // same bits as the largest root, one root instead of k.
        double radius2 = 0.0, hl = kInf, hh = -kInf;
        for (int i = 0; i < k; ++i) {
            const Vec3 d = v[i] - c;
            radius2 = std::max(radius2, glm::dot(d, d));
            const double h = glm::dot(v[i] - s0, ns);
            hl = std::min(hl, h);
            hh = std::max(hh, h);
        }
        const double radius = std::sqrt(radius2);
        // A cell that touches the source's plane (an edge in contact with it,
        // within rounding of the cell's size, whose sign is rounding alone)
        // counts as straddling it: the factor falls to 0 along that edge.
        const double touch = 1e-9 * radius;
        if (hl < touch && hh > -touch) return false;
        tilt = (hh - hl) / std::abs(hh + hl);
        // The source's bounding sphere first: a lower bound on the distance,
        // so a cell it finds far is far by the exact test too.
        const double dSphere = glm::length(c - sc) - sr;
        if (dSphere > kFarRatio * radius) {
            ratio = radius / dSphere;
            return true;
        }
        // Distance from c to the source polygon.
        const double h = glm::dot(c - s0, ns);
        const Vec3 q = c - h * ns;
        bool inside = true;
        double best = kInf;
        for (std::size_t i = 0; i < S.size(); ++i) {
            const Vec3 a = S[i], b = S[(i + 1) % S.size()];
            if (glm::dot(glm::cross(b - a, q - a), ns) < 0.0) inside = false;
            best = std::min(best, segmentDistance(c, a, b));
        }
        const double dist = inside ? std::abs(h) : best;
        ratio = radius / dist;
        return dist > kFarRatio * radius;
    }
    /// Cells at least this many of their radii from the source take the
    /// a-priori estimate farError; nearer ones compare two levels.
    static constexpr double kFarRatio = 3.0;
    /// Near the source, the difference of two levels estimates the coarser
    /// level's error, which bounds the finer's where the kernel is smooth
    /// on the cell's scale. Where it is not (a contact, the source next to
    /// the cell), the two levels of the whole element can agree by chance:
    /// a Cornell link erred 10% under a 1% tolerance with one level. So
    /// near cells split at least once, and the difference counts four
    /// times (sampled links of the Cornell box and the furnished room erred
    /// by up to 3 times the plain difference; test_quadrature_error.cpp).
    static constexpr int kMinNearDepth = 1;
    /// The largest aspect (long over short extent) of a quad receiver that
    /// the rule takes whole; a longer one is cut into pieces first.
    static constexpr double kMaxAspect = 2.0;
    static constexpr double kNearFactor = 4.0;

    /// The estimated error of a rule of degree `degree` with value `est` on
    /// a cell that isFar accepts. F(x) = h(x) G(x) with h the height above
    /// the source's plane, linear in x, and G smooth on the scale of the
    /// distance to the source: the rule's relative error is of order
    /// ratio^degree (ratio + tilt), with tilt the relative change of h over
    /// the cell (the kernel's variation bounded from the cell's geometry,
    /// not from its samples, which can agree by accident). The constant
    /// covers sampled links of the Cornell box and the furnished room, which
    /// erred by up to 3 times the estimate with the constant 1
    /// (test_quadrature_error.cpp).
    static double farError(double est, double ratio, double tilt, int degree) {
        double power = ratio * ratio;
        for (int d = 2; d < degree; ++d) power *= ratio;
        return kFarFactor * std::abs(est) * power * (ratio + tilt);
    }
    static constexpr double kFarFactor = 4.0;
    /// Take the Gauss rule (16 samples) where its estimate meets the cell's
    /// share and one split would not do: the base rule on the quarters,
    /// each about a quarter of `est` at half the ratio and tilt with half
    /// the allowance, over theirs (8 samples suffice where it is not).
    static bool higherOrderPays(double est, double ratio, double tilt, int baseDegree,
                                int gaussDegree, double allowed) {
        if (farError(0.25 * est, 0.5 * ratio, 0.5 * tilt, baseDegree) <= 0.5 * allowed)
            return false;
        return farError(est, ratio, tilt, gaussDegree) <= allowed;
    }

    /// Where the base rule's a-priori estimate is over a far cell's share
    /// of the tolerance, the cell's size-to-distance ratio may still let a
    /// rule of higher order meet it without splitting: the product of
    /// 4-point Gauss-Legendre rules (16 samples in two batches against at
    /// least 8 + 32 for two levels of the base rule), of degree 7 on a
    /// parallelogram and 6 on other quads (the bilinear map and its
    /// Jacobian cost one) and on a triangle collapsed from the square (Duffy
    /// 1982; its Jacobian vanishes at the collapsed corner), with the same
    /// estimate farError at that degree.
    static constexpr double kGaussNode[4] = {0.5 * (1.0 - 0.8611363115940526),
                                             0.5 * (1.0 - 0.3399810435848563),
                                             0.5 * (1.0 + 0.3399810435848563),
                                             0.5 * (1.0 + 0.8611363115940526)};
    static constexpr double kGaussWeight[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461,
                                               0.5 * 0.6521451548625461, 0.5 * 0.3478548451374538};
    /// The Gauss product rule's integral over quad v (bilinear map from the
    /// unit square).
    double gaussQuad(const Vec3* v) {
        Vec3 pts[16];
        double w[16];
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                const double u = kGaussNode[i], t = kGaussNode[j];
                pts[4 * i + j] = (1 - u) * (1 - t) * v[0] + u * (1 - t) * v[1] + u * t * v[2] +
                                 (1 - u) * t * v[3];
                const Vec3 xu = (1 - t) * (v[1] - v[0]) + t * (v[2] - v[3]);
                const Vec3 xt = (1 - u) * (v[3] - v[0]) + u * (v[2] - v[1]);
                w[4 * i + j] = kGaussWeight[i] * kGaussWeight[j] * glm::length(glm::cross(xu, xt));
            }
        double fp[16];
        f(pts, 16, fp);
        double sum = 0.0;
        for (int i = 0; i < 16; ++i) sum += w[i] * fp[i];
        return sum;
    }
    /// The collapsed Gauss rule's integral over triangle v: x = v0 + u (v1 -
    /// v0) + u t (v2 - v1), Jacobian u |(v1 - v0) x (v2 - v1)|.
    double gaussTri(const Vec3* v) {
        Vec3 pts[16];
        double w[16];
        const double twiceArea = glm::length(glm::cross(v[1] - v[0], v[2] - v[1]));
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                const double u = kGaussNode[i], t = kGaussNode[j];
                pts[4 * i + j] = v[0] + u * (v[1] - v[0]) + (u * t) * (v[2] - v[1]);
                w[4 * i + j] = kGaussWeight[i] * kGaussWeight[j] * u * twiceArea;
            }
        double fp[16];
        f(pts, 16, fp);
        double sum = 0.0;
        for (int i = 0; i < 16; ++i) sum += w[i] * fp[i];
        return sum;
    }

    static double quadRule(double area, const double* fv, double fc) {
        return area * ((fv[0] + fv[1] + fv[2] + fv[3]) / 12.0 + (2.0 / 3.0) * fc);
    }
    static double triRule(double area, const double* fv, double fc) {
        return area * ((fv[0] + fv[1] + fv[2]) / 12.0 + 0.75 * fc);
    }
    static double area3(Vec3 a, Vec3 b, Vec3 c) {
        return 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    /// The centre sample of quadRule on quad v: the vertex mean m on a
    /// parallelogram (within rounding of its size); elsewhere the point
    /// that makes the rule exact for linear functions, m + 3/2 (g - m) for
    /// the area centroid g (the corners weigh as their mean, a third). At
    /// m itself the rule is first-order on a trapezoid: errors up to 1.9%
    /// on cells that isFar accepts.
    /// `area`, if given, receives the quad's area (its two triangles').
    static Vec3 quadCentre(const Vec3* v, double* area = nullptr) {
        const Vec3 m = 0.25 * (v[0] + v[1] + v[2] + v[3]);
        const double a1 = area3(v[0], v[1], v[2]), a2 = area3(v[0], v[2], v[3]);
        if (area) *area = a1 + a2;
        if (!(a1 + a2 > 0.0)) return m;
        const Vec3 g = (a1 * (v[0] + v[1] + v[2]) + a2 * (v[0] + v[2] + v[3])) / (3.0 * (a1 + a2));
        const Vec3 d = g - m, diag = v[2] - v[0];
        if (glm::dot(d, d) <= 1e-18 * glm::dot(diag, diag)) return m;
        return m + 1.5 * d;
    }

    /// The quad rule integrates cubics on a parallelogram, quadratics
    /// (nearly) on a cell close to one.
    static bool parallelogram(const Vec3* v) {
        const Vec3 d = v[0] + v[2] - v[1] - v[3], diag = v[2] - v[0];
        return glm::dot(d, d) <= 1e-18 * glm::dot(diag, diag);
    }

    double quad(const Vec3* v, const double* fv, double fc, double area, double est, int depth) {
        if (depth >= maxDepth) return est;  // the base rule alone
        double ratio, tilt;
        const bool singular = touchCount > 0 && singularAt(v, 4);
        if (!singular && isFar(v, 4, ratio, tilt)) {
            const bool par = parallelogram(v);
            const double allowed = tolPerSqrtArea * std::sqrt(area);
            const double e = farError(est, ratio, tilt, par ? 3 : 2);
            if (e <= allowed) {
                err += e;
                return est;
            }
            if (higherOrderPays(est, ratio, tilt, par ? 3 : 2, par ? 7 : 6, allowed)) {
                const double g = gaussQuad(v);
                err += farError(g, ratio, tilt, par ? 7 : 6);
                return g;
            }
        }
        const Vec3 c = quadCentre(v);  // where fc was sampled
        // The four edge midpoints and the four quarters' centres, in one batch.
        Vec3 pts[8] = {0.5 * (v[0] + v[1]), 0.5 * (v[1] + v[2]), 0.5 * (v[2] + v[3]),
                       0.5 * (v[3] + v[0])};
        const Vec3* m = pts;
        const Vec3 kv[4][4] = {{v[0], m[0], c, m[3]},
                               {m[0], v[1], m[1], c},
                               {c, m[1], v[2], m[2]},
                               {m[3], c, m[2], v[3]}};
        double ka[4];
        for (int i = 0; i < 4; ++i) pts[4 + i] = quadCentre(kv[i], &ka[i]);
        double fp[8];
        f(pts, 8, fp);
        const double* fm = fp;
        const double* kc = fp + 4;
        const double kf[4][4] = {{fv[0], fm[0], fc, fm[3]},
                                 {fm[0], fv[1], fm[1], fc},
                                 {fc, fm[1], fv[2], fm[2]},
                                 {fm[3], fc, fm[2], fv[3]}};
        double ke[4], sum = 0.0;
        for (int i = 0; i < 4; ++i) sum += ke[i] = quadRule(ka[i], kf[i], kc[i]);
        const double e = kNearFactor * std::abs(sum - est);
        const bool met = e <= tolPerSqrtArea * std::sqrt(area);
        // A cell holding a jump of F (singularAt) splits down to maxDepth.
        if ((depth >= kMinNearDepth && met && !singular) || depth + 1 >= maxDepth) {
            err += e;
            if (!met) unmet += e;
            return sum;
        }
        double total = 0.0;
        for (int i = 0; i < 4; ++i) total += quad(kv[i], kf[i], kc[i], ka[i], ke[i], depth + 1);
        return total;
    }

    double tri(const Vec3* v, const double* fv, double fc, double area, double est, int depth) {
        if (depth >= maxDepth) return est;  // the base rule alone
        double ratio, tilt;
        const bool singular = touchCount > 0 && singularAt(v, 3);
        if (!singular && isFar(v, 3, ratio, tilt)) {
            const double allowed = tolPerSqrtArea * std::sqrt(area);
            const double e = farError(est, ratio, tilt, 2);
            if (e <= allowed) {
                err += e;
                return est;
            }
            if (higherOrderPays(est, ratio, tilt, 2, 6, allowed)) {
                const double g = gaussTri(v);
                err += farError(g, ratio, tilt, 6);
                return g;
            }
        }
        // The three edge midpoints and the four children's centres, in one batch.
        Vec3 pts[7] = {0.5 * (v[0] + v[1]), 0.5 * (v[1] + v[2]), 0.5 * (v[2] + v[0])};
        const Vec3* m = pts;
        const Vec3 kv[4][3] = {
            {v[0], m[0], m[2]}, {m[0], v[1], m[1]}, {m[2], m[1], v[2]}, {m[1], m[2], m[0]}};
        for (int i = 0; i < 4; ++i) pts[3 + i] = (kv[i][0] + kv[i][1] + kv[i][2]) / 3.0;
        double fp[7];
        f(pts, 7, fp);
        const double* fm = fp;
        const double* kc = fp + 3;
        const double kf[4][3] = {{fv[0], fm[0], fm[2]},
                                 {fm[0], fv[1], fm[1]},
                                 {fm[2], fm[1], fv[2]},
                                 {fm[1], fm[2], fm[0]}};
        double ke[4], sum = 0.0;
        const double ka = 0.25 * area;
        for (int i = 0; i < 4; ++i) sum += ke[i] = triRule(ka, kf[i], kc[i]);
        const double e = kNearFactor * std::abs(sum - est);
        const bool met = e <= tolPerSqrtArea * std::sqrt(area);
        // A cell holding a jump of F (singularAt) splits down to maxDepth.
        if ((depth >= kMinNearDepth && met && !singular) || depth + 1 >= maxDepth) {
            err += e;
            if (!met) unmet += e;
            return sum;
        }
        double total = 0.0;
        for (int i = 0; i < 4; ++i) total += tri(kv[i], kf[i], kc[i], ka, ke[i], depth + 1);
        return total;
    }
};

}  // namespace

ElementFormFactor elementFormFactor(std::span<const Vec3> r, Vec3 nr, std::span<const Vec3> s,
                                    Vec3 ns, double relTol, int maxDepth,
                                    const ElementFormFactor* base, std::span<const Vec3> extra,
                                    double* extraValues, double farFieldTolerance) {
    ElementFormFactor out;
    if (r.size() < 3 || s.size() < 3) return out;
    // Every receiver point has the receiver's plane as its tangent plane: a
    // source that crosses it is clipped to its front once here (Sutherland
    // and Hodgman 1974), not at every point by the kernel's reference form.
    std::vector<Vec3> clipped;
    {
        double hmin = kInf, hmax = -kInf, extent2 = 0.0;
        for (const Vec3& v : s) {
            const double h = glm::dot(v - r[0], nr);
            hmin = std::min(hmin, h);
            hmax = std::max(hmax, h);
            extent2 = std::max(extent2, glm::dot(v - s[0], v - s[0]));
        }
        const double eps = 1e-12 * std::sqrt(extent2);
        if (hmin < -eps && hmax > eps && s.size() < std::size_t(LambertSource::kMaxVertices)) {
            clipped = clipToHalfSpace(s, r[0], nr);
            if (clipped.size() < 3) {
                for (std::size_t i = 0; i < extra.size(); ++i) extraValues[i] = 0.0;
                return out;
            }
            s = clipped;
        }
    }
    // And the receiver to the source's front, where the adaptive rule
    // runs: F(x), one-sided, is 0 behind the source's plane and h(x) G(x)
    // in front (h the height above that plane, G smooth away from the
    // source), so it kinks along the line where that plane crosses the
    // receiver, and two levels of a cell the line crosses can agree by
    // chance (a furnished-room link, the plane of a wall piece crossing a
    // triangle of the floor: an error 2.8 times the estimate). Over the
    // front part alone F is smooth up to that line, where it falls to 0;
    // the mean stays one over the whole receiver. The base rule alone
    // (maxDepth 0) keeps the receiver's corners, whose samples a finer
    // call may reuse.
    std::vector<Vec3> front;
    double wholeArea = 0.0;
    if (maxDepth > 0) {
        double hmin = kInf, hmax = -kInf, size = 0.0;
        for (const Vec3& v : r) {
            const double h = glm::dot(v - s[0], ns);
            hmin = std::min(hmin, h);
            hmax = std::max(hmax, h);
            size = std::max(size, glm::length(v - r[0]));
        }
        // Beyond the nudge below, which moves points that close in front.
        const double eps = 1e-6 * size;
        if (hmin < -eps && hmax > eps) {
            wholeArea = polygonArea(r);
            front = clipToHalfSpace(r, s[0], ns);
            if (front.size() < 3 || !(wholeArea > 0.0)) {
                for (std::size_t i = 0; i < extra.size(); ++i)
                    extraValues[i] = lambertFormFactor(extra[i], nr, s, ns);
                return out;
            }
            r = front;
            base = nullptr;  // its samples are at the whole receiver's points
        }
    }
    const std::size_t k = r.size();
    Integrator in{s, LambertSource(s, ns), ns, nr, s[0], Vec3(0.0), 0.0, 0.0, 0.0, maxDepth};
    const Vec3 away = ns - glm::dot(ns, nr) * nr;
    in.away = unitOrZero(away);
    in.awayDot = glm::dot(in.away, ns);
    double size = 0.0;
    for (std::size_t i = 1; i < k; ++i) size = std::max(size, glm::dot(r[i] - r[0], r[i] - r[0]));
    size = std::sqrt(size);  // the largest distance: the root of the largest square
    in.nudge = 1e-6 * size;
    for (const Vec3& v : s) in.sc += v;
    in.sc /= double(s.size());
    for (const Vec3& v : s) in.sr = std::max(in.sr, glm::dot(v - in.sc, v - in.sc));
    in.sr = std::sqrt(in.sr);
    for (const Vec3& v : s)
        if (std::abs(glm::dot(v - r[0], nr)) <= in.nudge && in.touchCount < LambertSource::kMaxVertices)
            in.touch[in.touchCount++] = v;
    if (farFieldTolerance > 0.0) {
        // Prepared only where some point of the receiver (within its radius
        // of its vertex mean) may be far enough (farFieldMinDistance).
        Vec3 rm(0.0);
        for (const Vec3& v : r) rm += v;
        rm /= double(k);
        double rr = 0.0;
        for (const Vec3& v : r) rr = std::max(rr, glm::length(v - rm));
        if (glm::length(rm - in.sc) + rr >= farFieldMinDistance(in.sr, farFieldTolerance)) {
            in.far = FarFieldSource(s, ns);
            in.farEval = FarFieldEvaluator(in.far, nr, farFieldTolerance);
            in.farTol = farFieldTolerance;
        }
    }

    double total = 0.0, area = 0.0;
    // Least-squares plane f = a + g . (x - c) through the corner and centre
    // samples, in an orthonormal basis (e1, e2) of the receiver's plane.
    const Vec3 e1 = unitOrZero(r[1] - r[0]), e2 = glm::cross(nr, e1);
    auto fitGradient = [&](std::span<const Vec3> pts, std::span<const double> vals) {
        Vec3 c(0.0);
        double fm = 0.0;
        for (std::size_t i = 0; i < pts.size(); ++i) {
            c += pts[i];
            fm += vals[i];
        }
        c /= double(pts.size());
        fm /= double(pts.size());
        double suu = 0, suv = 0, svv = 0, suf = 0, svf = 0;
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const double u = glm::dot(pts[i] - c, e1), v = glm::dot(pts[i] - c, e2);
            const double df = vals[i] - fm;
            suu += u * u;
            suv += u * v;
            svv += v * v;
            suf += u * df;
            svf += v * df;
        }
        const double det = suu * svv - suv * suv;
        if (!(std::abs(det) > 1e-30 * (suu * svv + 1e-300))) return Vec3(0.0);
        const double gu = (svv * suf - suv * svf) / det, gv = (suu * svf - suv * suf) / det;
        return gu * e1 + gv * e2;
    };
    // The base rule's samples, from `base` when it has them (its lo and hi
    // are then those of exactly these samples).
    const bool reuse = base != nullptr && base->sampleCount == int(k) + 1;
    if (reuse) {
        in.lo = base->lo;
        in.hi = base->hi;
    }
    // The corners and the centre, in one batch.
    auto baseSamples = [&](const Vec3* pts, int m, double* out) {
        if (reuse) {
            std::copy(base->samples, base->samples + m, out);
            in.f(pts, 0, out, extra, extraValues);
        } else {
            in.f(pts, m, out, extra, extraValues);
        }
    };
    if (k == 4) {
        const Vec3 bpts[5] = {r[0], r[1], r[2], r[3], Integrator::quadCentre(r.data(), &area)};
        double bf[5];
        baseSamples(bpts, 5, bf);
        const double fv[4] = {bf[0], bf[1], bf[2], bf[3]};
        const double fc = bf[4];
        std::copy(fv, fv + 4, out.samples);
        out.samples[4] = fc;
        out.sampleCount = 5;
        {
            const double vals[5] = {fv[0], fv[1], fv[2], fv[3], fc};
            // Reused samples at the same points give base's gradient.
            out.gradient = reuse ? base->gradient : fitGradient(bpts, vals);
        }
        const double est = Integrator::quadRule(area, fv, fc);
        in.tolPerSqrtArea = relTol * std::max(std::abs(est), 1e-12 * area) / std::sqrt(area);
        // A long, thin receiver is cut across its long direction into n
        // pieces of aspect at most kMaxAspect first, each integrated
        // adaptively from depth 0. The rule splits a cell into four similar
        // quarters, so a needle stays a needle at every level, and two
        // levels of it sample the kernel across its width at its corners
        // and centre only: along a contact or a near source on its long
        // side, or a source corner touching its plane near its end, the
        // kernel changes on the scale of the width, and the levels agree by
        // chance (furnished-room links from a chair leg's 5 mm by 21 cm face
        // to the floor erred 7 to 11 times their estimates; a Cornell floor
        // strip 5.5 by 35 mm next to the wall, 1.9 times; test
        // QuadratureError.ThinReceiverInContactWithTheSourceIsWithinTheEstimate).
        const double lu = std::max(glm::length(r[1] - r[0]), glm::length(r[2] - r[3]));
        const double lv = std::max(glm::length(r[3] - r[0]), glm::length(r[2] - r[1]));
        const double aspect = std::max(lu, lv) / std::max(std::min(lu, lv), 1e-300);
        const int pieces = maxDepth > 0 && aspect > Integrator::kMaxAspect
                               ? int(std::min(std::ceil(aspect / Integrator::kMaxAspect), 64.0))
                               : 1;
        if (pieces == 1) {
            total = in.quad(r.data(), fv, fc, area, est, 0);
        } else {
            // The pieces' corners on the two long edges (a to b and d to c),
            // at fractions i / pieces, and their centres.
            const bool alongU = lu >= lv;
            const Vec3 a = r[0], b = alongU ? r[1] : r[3], c = r[2], d = alongU ? r[3] : r[1];
            const double fa = fv[0], fb = alongU ? fv[1] : fv[3], fcc = fv[2],
                         fd = alongU ? fv[3] : fv[1];
            const std::size_t np = std::size_t(pieces);
            std::vector<Vec3> pv(np * 4);
            std::vector<double> pf(np * 5), pa(np);
            std::vector<Vec3> ab(std::size_t(pieces) + 1), dc(std::size_t(pieces) + 1);
            std::vector<double> fab(std::size_t(pieces) + 1), fdc(std::size_t(pieces) + 1);
            for (int i = 0; i <= pieces; ++i) {
                const double t = double(i) / double(pieces);
                ab[std::size_t(i)] = i == pieces ? b : a + t * (b - a);
                dc[std::size_t(i)] = i == pieces ? c : d + t * (c - d);
            }
            fab[0] = fa;
            fab[std::size_t(pieces)] = fb;
            fdc[0] = fd;
            fdc[std::size_t(pieces)] = fcc;
            std::vector<Vec3> pts;
            for (int i = 1; i < pieces; ++i) {
                pts.push_back(ab[std::size_t(i)]);
                pts.push_back(dc[std::size_t(i)]);
            }
            for (int i = 0; i < pieces; ++i) {
                // Counter-clockwise as r: a, b, c, d is r's order when
                // alongU, and its reverse (a, d, c, b) otherwise.
                Vec3* q = &pv[std::size_t(i) * 4];
                q[0] = ab[std::size_t(i)];
                q[1] = ab[std::size_t(i) + 1];
                q[2] = dc[std::size_t(i) + 1];
                q[3] = dc[std::size_t(i)];
                if (!alongU) std::swap(q[1], q[3]);
                pts.push_back(Integrator::quadCentre(q, &pa[std::size_t(i)]));
            }
            std::vector<double> fp(pts.size());
            for (std::size_t at = 0; at < pts.size(); at += 16)
                in.f(&pts[at], int(std::min<std::size_t>(16, pts.size() - at)), &fp[at]);
            for (int i = 1; i < pieces; ++i) {
                fab[std::size_t(i)] = fp[std::size_t(2 * (i - 1))];
                fdc[std::size_t(i)] = fp[std::size_t(2 * (i - 1) + 1)];
            }
            for (int i = 0; i < pieces; ++i) {
                double* g = &pf[std::size_t(i) * 5];
                g[0] = fab[std::size_t(i)];
                g[1] = fab[std::size_t(i) + 1];
                g[2] = fdc[std::size_t(i) + 1];
                g[3] = fdc[std::size_t(i)];
                if (!alongU) std::swap(g[1], g[3]);
                g[4] = fp[std::size_t(2 * (pieces - 1) + i)];
            }
            for (int i = 0; i < pieces; ++i) {
                const double* g = &pf[std::size_t(i) * 5];
                const double ai = pa[std::size_t(i)];
                total += in.quad(&pv[std::size_t(i) * 4], g, g[4], ai,
                                 Integrator::quadRule(ai, g, g[4]), 0);
            }
        }
    } else if (k == 3) {
        const Vec3 bpts[4] = {r[0], r[1], r[2], (r[0] + r[1] + r[2]) / 3.0};
        double bf[4];
        baseSamples(bpts, 4, bf);
        const double fv[3] = {bf[0], bf[1], bf[2]};
        const double fc = bf[3];
        std::copy(fv, fv + 3, out.samples);
        out.samples[3] = fc;
        out.sampleCount = 4;
        {
            const Vec3 pts[4] = {r[0], r[1], r[2], (r[0] + r[1] + r[2]) / 3.0};
            const double vals[4] = {fv[0], fv[1], fv[2], fc};
            out.gradient = reuse ? base->gradient : fitGradient(pts, vals);
        }
        area = Integrator::area3(r[0], r[1], r[2]);
        const double est = Integrator::triRule(area, fv, fc);
        in.tolPerSqrtArea = relTol * std::max(std::abs(est), 1e-12 * area) / std::sqrt(area);
        total = in.tri(r.data(), fv, fc, area, est, 0);
    } else {
        // A fan of triangles about the centroid.
        in.f(nullptr, 0, nullptr, extra, extraValues);
        const Vec3 c = polygonCentroid(r);
        const double fc = in.f(c);
        std::vector<double> fv(k);
        for (std::size_t i = 0; i < k; ++i) fv[i] = in.f(r[i]);
        {
            std::vector<Vec3> pts(r.begin(), r.end());
            std::vector<double> vals(fv);
            pts.push_back(c);
            vals.push_back(fc);
            out.gradient = fitGradient(pts, vals);
        }
        std::vector<double> ests(k), areas(k), cents(k);
        double est0 = 0.0;
        for (std::size_t i = 0; i < k; ++i) {
            const Vec3 t[3] = {c, r[i], r[(i + 1) % k]};
            areas[i] = Integrator::area3(t[0], t[1], t[2]);
            cents[i] = in.f((t[0] + t[1] + t[2]) / 3.0);
            const double f3[3] = {fc, fv[i], fv[(i + 1) % k]};
            est0 += ests[i] = Integrator::triRule(areas[i], f3, cents[i]);
            area += areas[i];
        }
        in.tolPerSqrtArea = relTol * std::max(std::abs(est0), 1e-12 * area) / std::sqrt(area);
        for (std::size_t i = 0; i < k; ++i) {
            const Vec3 t[3] = {c, r[i], r[(i + 1) % k]};
            const double f3[3] = {fc, fv[i], fv[(i + 1) % k]};
            total += in.tri(t, f3, cents[i], areas[i], ests[i], 0);
        }
    }
    if (!front.empty()) {
        // Means over the whole receiver; its samples are not the base
        // rule's of it.
        area = wholeArea;
        out.sampleCount = 0;
    }
    out.mean = area > 0.0 ? std::max(total, 0.0) / area : 0.0;
    out.lo = in.lo;
    out.hi = in.hi;
    out.evaluations = in.evals;
    // Each far-field sample errs by at most farMax of its value and the
    // rule's weights are positive: at most farMax of the integral.
    in.err += in.farMax * std::abs(total);
    out.error = area > 0.0 ? in.err / area : 0.0;
    out.unmetError = area > 0.0 ? in.unmet / area : 0.0;
    return out;
}

}  // namespace hrad::hierarchy
