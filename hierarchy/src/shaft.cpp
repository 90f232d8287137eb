#include <hrad/hierarchy/shaft.h>

#include <algorithm>
#include <numeric>

namespace hrad::hierarchy {

bool Shaft::separates(std::span<const Vec3> poly, double tol) const {
    for (const Plane& p : planes) {
        bool allOut = true;
        for (const Vec3& v : poly)
            if (glm::dot(p.n, v) < p.d - tol) {
                allOut = false;
                break;
            }
        if (allOut) return true;
    }
    return false;
}

bool Shaft::separates(const Bounds3& b, double tol) const {
    // Within `tol` of the shaft's surface counts as outside: such a patch
    // cannot cross the interior that the segments pass through.
    for (int k = 0; k < 3; ++k)
        if (b.lo[k] >= box.hi[k] - tol || b.hi[k] <= box.lo[k] + tol) return true;
    for (const Plane& p : planes) {
        // The box corner furthest inside the plane.
        const Vec3 c(p.n.x >= 0 ? b.lo.x : b.hi.x, p.n.y >= 0 ? b.lo.y : b.hi.y,
                     p.n.z >= 0 ? b.lo.z : b.hi.z);
        if (glm::dot(p.n, c) >= p.d - tol) return true;
    }
    return false;
}

namespace {

void tryPlane(Vec3 n, Vec3 through, std::span<const Vec3> a, std::span<const Vec3> b, double tol,
              std::vector<Shaft::Plane>& out) {
    const double len = glm::length(n);
    if (!(len > 0.0)) return;
    // Heights against the unnormalised n (tol scaled alike), stopping at
    // the first pair of vertices on both sides: most candidate planes of
    // two polygons that face each other are not supporting ones.
    const double t = tol * len;
    double d = glm::dot(n, through);
    double lo = kInf, hi = -kInf;
    for (std::span<const Vec3> poly : {a, b})
        for (const Vec3& v : poly) {
            const double s = glm::dot(n, v) - d;
            lo = std::min(lo, s);
            hi = std::max(hi, s);
            if (lo < -t && hi > t) return;  // not a supporting plane
        }
    n /= len;
    d /= len;
    lo /= len;
    hi /= len;
    Shaft::Plane p;
    if (hi <= tol) {
        p = {n, d + std::max(hi, 0.0)};
    } else if (lo >= -tol) {
        p = {-n, -d - std::min(lo, 0.0)};
    } else {
        return;  // not a supporting plane
    }
    for (const Shaft::Plane& q : out)
        if (glm::dot(q.n, p.n) > 1.0 - 1e-12 && std::abs(q.d - p.d) <= tol) return;
    out.push_back(p);
}

}  // namespace

void buildShaft(std::span<const Vec3> a, std::span<const Vec3> b, double tol, Shaft& out) {
    out.planes.clear();
    out.box = Bounds3{};
    for (const Vec3& v : a) out.box.extend(v);
    for (const Vec3& v : b) out.box.extend(v);
    tryPlane(newellNormal(a), a[0], a, b, tol, out.planes);
    tryPlane(newellNormal(b), b[0], a, b, tol, out.planes);
    auto edgeVertex = [&](std::span<const Vec3> p, std::span<const Vec3> q) {
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vec3 e0 = p[i], e1 = p[(i + 1) % p.size()];
            for (const Vec3& w : q)
                tryPlane(glm::cross(e1 - e0, w - e0), e0, a, b, tol, out.planes);
        }
    };
    edgeVertex(a, b);
    edgeVertex(b, a);
}

}  // namespace hrad::hierarchy
