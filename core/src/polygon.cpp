#include <hrad/core/error.h>
#include <hrad/core/polygon.h>

#include <cmath>
#include <numeric>

namespace hrad {

Frame Frame::fromNormal(Vec3 o, Vec3 n, Vec3 uHint) {
    Frame f;
    f.origin = o;
    f.n = glm::normalize(n);
    Vec3 u = uHint - glm::dot(uHint, f.n) * f.n;
    // Written so that a zero hint takes this branch even with flush-to-zero on
    // (Embree enables it on its worker threads).
    if (!(glm::length(u) > 1e-12 * glm::length(uHint))) {
        // Any direction perpendicular to n (Duff et al. 2017 branchless basis).
        const double s = std::copysign(1.0, f.n.z);
        const double a = -1.0 / (s + f.n.z);
        const double b = f.n.x * f.n.y * a;
        u = Vec3(1.0 + s * f.n.x * f.n.x * a, s * b, -s * f.n.x);
    }
    f.u = glm::normalize(u);
    f.v = glm::cross(f.n, f.u);
    return f;
}

Vec3 newellNormal(std::span<const Vec3> poly) {
    Vec3 n(0.0);
    const std::size_t k = poly.size();
    // Relative to the first vertex, for accuracy far from the origin.
    const Vec3 o = k ? poly[0] : Vec3(0.0);
    for (std::size_t i = 0; i < k; ++i) {
        const Vec3 a = poly[i] - o, b = poly[(i + 1) % k] - o;
        n += glm::cross(a, b);
    }
    return n;
}

double polygonArea(std::span<const Vec3> poly) {
    return 0.5 * glm::length(newellNormal(poly));
}

Vec3 polygonCentroid(std::span<const Vec3> poly) {
    const Vec3 n = newellNormal(poly);
    const double len = glm::length(n);
    if (len == 0.0 || poly.size() < 3) {
        Vec3 c(0.0);
        for (const Vec3& p : poly) c += p;
        return poly.empty() ? c : c / double(poly.size());
    }
    const Vec3 nn = n / len;
    Vec3 c(0.0);
    double a = 0.0;
    for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
        const double t = 0.5 * glm::dot(glm::cross(poly[i] - poly[0], poly[i + 1] - poly[0]), nn);
        c += t * (poly[0] + poly[i] + poly[i + 1]) / 3.0;
        a += t;
    }
    return c / a;
}

double polygonDiameter(std::span<const Vec3> poly) {
    double d = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i)
        for (std::size_t j = i + 1; j < poly.size(); ++j)
            d = std::max(d, glm::length(poly[i] - poly[j]));
    return d;
}

double planarityDeviation(std::span<const Vec3> poly) {
    const Vec3 n = newellNormal(poly);
    const double len = glm::length(n);
    if (len == 0.0) return 0.0;
    Vec3 c(0.0);
    for (const Vec3& p : poly) c += p;
    c /= double(poly.size());
    double dev = 0.0;
    for (const Vec3& p : poly) dev = std::max(dev, std::abs(glm::dot(p - c, n / len)));
    return dev;
}

double signedArea2d(std::span<const Vec2> poly) {
    double a = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) a += cross2(poly[i], poly[(i + 1) % poly.size()]);
    return 0.5 * a;
}

bool isConvex2d(std::span<const Vec2> poly) {
    const std::size_t k = poly.size();
    if (k < 3) return false;
    const double sign = signedArea2d(poly) >= 0 ? 1.0 : -1.0;
    double scale = 0.0;
    for (const Vec2& p : poly) scale = std::max(scale, glm::length(p - poly[0]));
    const double tol = 1e-12 * scale * scale;
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % k], c = poly[(i + 2) % k];
        if (sign * cross2(b - a, c - b) < -tol) return false;
    }
    return true;
}

std::optional<std::pair<int, int>> selfIntersection2d(std::span<const Vec2> poly) {
    const int k = int(poly.size());
    if (k < 3) return std::nullopt;
    double scale = 0.0;
    for (const Vec2& p : poly) scale = std::max(scale, glm::length(p - poly[0]));
    const double tol = 1e-12 * scale * scale;
    auto orient = [](Vec2 a, Vec2 b, Vec2 c) { return cross2(b - a, c - a); };
    // Turning number: a polygon that winds around more than once (a
    // pentagram, a square traversed twice) may turn one way throughout.
    double turning = 0.0;
    bool left = false, right = false;
    for (int i = 0; i < k; ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % k], c = poly[(i + 2) % k];
        const double cr = cross2(b - a, c - b), dt = glm::dot(b - a, c - b);
        turning += std::atan2(cr, dt);
        left = left || cr > tol;
        right = right || cr < -tol;
        // A spike: the next edge runs back along this one.
        if (std::abs(cr) <= tol && dt < 0) return std::pair{i, (i + 1) % k};
    }
    if (std::abs(turning) > 3.0 * kPi) return std::pair{0, 0};
    if (!(left && right)) return std::nullopt;  // convex and winding once: simple
    auto onSegment = [&](Vec2 a, Vec2 b, Vec2 p) {
        const double len2 = glm::dot(b - a, b - a);
        const double t = glm::dot(p - a, b - a);
        return std::abs(orient(a, b, p)) <= tol && t >= -tol && t <= len2 + tol;
    };
    for (int i = 0; i < k; ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % k];
        const Vec2 lo = glm::min(a, b), hi = glm::max(a, b);
        for (int j = i + 2; j < k; ++j) {
            if (i == 0 && j == k - 1) continue;  // adjacent through the closing edge
            const Vec2 c = poly[j], d = poly[(j + 1) % k];
            const double m = 1e-12 * scale;
            if (std::max(c.x, d.x) < lo.x - m || std::min(c.x, d.x) > hi.x + m ||
                std::max(c.y, d.y) < lo.y - m || std::min(c.y, d.y) > hi.y + m)
                continue;
            const double d1 = orient(c, d, a), d2 = orient(c, d, b);
            const double d3 = orient(a, b, c), d4 = orient(a, b, d);
            const bool cross = ((d1 > tol && d2 < -tol) || (d1 < -tol && d2 > tol)) &&
                               ((d3 > tol && d4 < -tol) || (d3 < -tol && d4 > tol));
            if (cross || onSegment(a, b, c) || onSegment(a, b, d) || onSegment(c, d, a) ||
                onSegment(c, d, b))
                return std::pair{i, j};
        }
    }
    return std::nullopt;
}

bool pointInConvex2d(std::span<const Vec2> poly, Vec2 p, double eps) {
    const std::size_t k = poly.size();
    const double sign = signedArea2d(poly) >= 0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % k];
        const Vec2 e = b - a;
        const double len = glm::length(e);
        if (len == 0.0) continue;
        if (sign * cross2(e, p - a) / len < -eps) return false;
    }
    return true;
}

std::vector<std::array<int, 3>> triangulate2d(std::span<const Vec2> poly) {
    // Ear clipping (Meisters 1975): O(n^2), fine for the small polygons of
    // scene files; degenerate input falls back to a fan.
    const int n = int(poly.size());
    std::vector<std::array<int, 3>> tris;
    if (n < 3) return tris;
    const double sign = signedArea2d(poly) >= 0 ? 1.0 : -1.0;
    std::vector<int> idx(n);
    std::iota(idx.begin(), idx.end(), 0);
    auto area2 = [&](int a, int b, int c) {
        return sign * cross2(poly[b] - poly[a], poly[c] - poly[a]);
    };
    auto inside = [&](int a, int b, int c, int p) {
        return area2(a, b, p) >= 0 && area2(b, c, p) >= 0 && area2(c, a, p) >= 0;
    };
    int guard = 0;
    while (idx.size() > 3 && guard < 4 * n * n) {
        bool clipped = false;
        const int m = int(idx.size());
        for (int i = 0; i < m; ++i) {
            const int a = idx[(i + m - 1) % m], b = idx[i], c = idx[(i + 1) % m];
            if (area2(a, b, c) <= 0) continue;
            bool ear = true;
            for (int j = 0; j < m && ear; ++j) {
                const int p = idx[j];
                if (p == a || p == b || p == c) continue;
                if (poly[p] == poly[a] || poly[p] == poly[b] || poly[p] == poly[c]) continue;
                if (inside(a, b, c, p)) ear = false;
            }
            if (!ear) continue;
            tris.push_back({a, b, c});
            idx.erase(idx.begin() + i);
            clipped = true;
            break;
        }
        ++guard;
        if (!clipped) break;
    }
    if (idx.size() == 3) {
        tris.push_back({idx[0], idx[1], idx[2]});
    } else if (idx.size() > 3) {
        for (std::size_t i = 1; i + 1 < idx.size(); ++i)
            tris.push_back({idx[0], idx[i], idx[i + 1]});
    }
    return tris;
}

std::vector<Vec3> clipToHalfSpace(std::span<const Vec3> poly, Vec3 p, Vec3 n) {
    std::vector<Vec3> out;
    const std::size_t k = poly.size();
    out.reserve(k + 1);
    for (std::size_t i = 0; i < k; ++i) {
        const Vec3 a = poly[i], b = poly[(i + 1) % k];
        const double da = glm::dot(a - p, n), db = glm::dot(b - p, n);
        if (da >= 0) out.push_back(a);
        if ((da >= 0) != (db >= 0)) {
            const double t = da / (da - db);
            out.push_back(a + t * (b - a));
        }
    }
    return out;
}

}  // namespace hrad
