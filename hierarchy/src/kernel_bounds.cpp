#include <hrad/core/segment_distance.h>
#include <hrad/hierarchy/kernel_bounds.h>

#include <algorithm>

namespace hrad::hierarchy {

namespace {

/// Distance from x to convex planar polygon p with unit normal n.
double pointPolygonDistance(Vec3 x, std::span<const Vec3> p, Vec3 n) {
    const double h = glm::dot(x - p[0], n);
    const Vec3 q = x - h * n;
    bool inside = true;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3 a = p[i], b = p[(i + 1) % p.size()];
        if (glm::dot(glm::cross(b - a, q - a), n) < 0.0) {
            inside = false;
            break;
        }
    }
    if (inside) return std::abs(h);
    double best = kInf;
    for (std::size_t i = 0; i < p.size(); ++i)
        best = std::min(best, hrad::segmentDistance(x, p[i], p[(i + 1) % p.size()]));
    return best;
}

/// Distance between segments p0-p1 and q0-q1 (Ericson, Real-Time Collision
/// Detection, 5.1.9).
double segmentDistance(Vec3 p0, Vec3 p1, Vec3 q0, Vec3 q1) {
    const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
    const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
    double s = 0.0, t = 0.0;
    if (a <= 0.0 && e <= 0.0) return glm::length(r);
    if (a <= 0.0) {
        t = std::clamp(f / e, 0.0, 1.0);
    } else {
        const double c = glm::dot(d1, r);
        if (e <= 0.0) {
            s = std::clamp(-c / a, 0.0, 1.0);
        } else {
            const double b = glm::dot(d1, d2), den = a * e - b * b;
            s = den > 0.0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
            t = (b * s + f) / e;
            if (t < 0.0) {
                t = 0.0;
                s = std::clamp(-c / a, 0.0, 1.0);
            } else if (t > 1.0) {
                t = 1.0;
                s = std::clamp((b - c) / a, 0.0, 1.0);
            }
        }
    }
    return glm::length((p0 + s * d1) - (q0 + t * d2));
}

/// Does segment p0-p1 cross convex polygon q (unit normal n)?
bool segmentCrossesPolygon(Vec3 p0, Vec3 p1, std::span<const Vec3> q, Vec3 n) {
    const double h0 = glm::dot(p0 - q[0], n), h1 = glm::dot(p1 - q[0], n);
    if ((h0 > 0.0 && h1 > 0.0) || (h0 < 0.0 && h1 < 0.0) || h0 == h1) return false;
    const Vec3 x = p0 + (h0 / (h0 - h1)) * (p1 - p0);
    for (std::size_t i = 0; i < q.size(); ++i) {
        const Vec3 a = q[i], b = q[(i + 1) % q.size()];
        if (glm::dot(glm::cross(b - a, x - a), n) < 0.0) return false;
    }
    return true;
}

}  // namespace

double convexPolygonDistance(std::span<const Vec3> a, Vec3 na, std::span<const Vec3> b, Vec3 nb) {
    double best = kInf;
    for (const Vec3& v : a) best = std::min(best, pointPolygonDistance(v, b, nb));
    for (const Vec3& v : b) best = std::min(best, pointPolygonDistance(v, a, na));
    for (std::size_t i = 0; i < a.size(); ++i) {
        const Vec3 a0 = a[i], a1 = a[(i + 1) % a.size()];
        if (segmentCrossesPolygon(a0, a1, b, nb)) return 0.0;
        for (std::size_t j = 0; j < b.size(); ++j)
            best = std::min(best, segmentDistance(a0, a1, b[j], b[(j + 1) % b.size()]));
    }
    for (std::size_t j = 0; j < b.size(); ++j)
        if (segmentCrossesPolygon(b[j], b[(j + 1) % b.size()], a, na)) return 0.0;
    return best;
}

double maxVertexDistance(std::span<const Vec3> a, std::span<const Vec3> b) {
    double best = 0.0;
    for (const Vec3& u : a)
        for (const Vec3& v : b) best = std::max(best, glm::dot(u - v, u - v));
    return std::sqrt(best);
}

FormFactorRange conservativeFormFactorRange(std::span<const Vec3> receiver, Vec3 nr,
                                            std::span<const Vec3> source, Vec3 ns, double areaS) {
    double hrLo = kInf, hrHi = -kInf, hsLo = kInf, hsHi = -kInf;
    for (const Vec3& y : source) {
        const double h = glm::dot(y - receiver[0], nr);
        hrLo = std::min(hrLo, h);
        hrHi = std::max(hrHi, h);
    }
    for (const Vec3& x : receiver) {
        const double h = glm::dot(x - source[0], ns);
        hsLo = std::min(hsLo, h);
        hsHi = std::max(hsHi, h);
    }
    FormFactorRange r;
    if (hrHi <= 0.0 || hsHi <= 0.0) return r;  // facing away: nothing passes
    hrLo = std::max(hrLo, 0.0);
    hsLo = std::max(hsLo, 0.0);
    const double dmin = convexPolygonDistance(receiver, nr, source, ns);
    const double dmax = maxVertexDistance(receiver, source);
    if (dmax > 0.0) r.lo = areaS * hrLo * hsLo / (kPi * dmax * dmax * dmax * dmax);
    if (dmin > 0.0) {
        const double kmax =
            std::min(1.0, hrHi / dmin) * std::min(1.0, hsHi / dmin) / (kPi * dmin * dmin);
        r.hi = std::min(1.0, areaS * kmax);
    } else {
        r.hi = 1.0;
    }
    r.lo = std::min(r.lo, r.hi);
    return r;
}

}  // namespace hrad::hierarchy
