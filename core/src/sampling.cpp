#include <hrad/core/sampling.h>

#include <hrad/core/polygon.h>

#include <algorithm>

namespace hrad {

std::uint64_t hashSeed(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
    auto mix = [](std::uint64_t z) {
        z += 0x9e3779b97f4a7c15ULL;
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    };
    return mix(a ^ mix(b ^ mix(c)));
}

PolygonSampler::PolygonSampler(std::span<const Vec3> poly) : v_(poly.begin(), poly.end()) {
    double acc = 0.0;
    for (std::size_t i = 1; i + 1 < v_.size(); ++i) {
        acc += 0.5 * glm::length(glm::cross(v_[i] - v_[0], v_[i + 1] - v_[0]));
        cdf_.push_back(acc);
    }
    area_ = acc;
    if (acc > 0)
        for (double& c : cdf_) c /= acc;
}

Vec3 PolygonSampler::sample(double u1, double u2) const {
    // Pick a fan triangle by area with u1, rescale u1 within it, then map the
    // square to the triangle by the square-root parametrisation (Shirley 1990).
    std::size_t t = std::lower_bound(cdf_.begin(), cdf_.end(), u1) - cdf_.begin();
    t = std::min(t, cdf_.size() - 1);
    const double lo = t ? cdf_[t - 1] : 0.0, hi = cdf_[t];
    const double s = hi > lo ? (u1 - lo) / (hi - lo) : 0.5;
    const double r = std::sqrt(std::clamp(s, 0.0, 1.0));
    const double b0 = 1.0 - r, b1 = r * (1.0 - u2), b2 = r * u2;
    return b0 * v_[0] + b1 * v_[t + 1] + b2 * v_[t + 2];
}

void stratifiedPoints(const PolygonSampler& s, int n, Rng& rng, std::vector<Vec3>& out) {
    out.clear();
    if (n <= 0) return;
    int k = int(std::sqrt(double(n)));
    while (n % k) --k;
    const int m = n / k;
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < m; ++j) {
            const double u1 = (i + rng.uniform()) / k, u2 = (j + rng.uniform()) / m;
            out.push_back(s.sample(u1, u2));
        }
}

}  // namespace hrad
