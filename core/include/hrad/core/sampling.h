// Deterministic random numbers and stratified samples on polygons.
#pragma once

#include <hrad/core/math.h>

#include <cstdint>
#include <span>
#include <vector>

namespace hrad {

/// PCG32 (O'Neill 2014): small, fast, and reproducible across platforms, so
/// that results do not depend on the thread that draws them.
class Rng {
  public:
    explicit Rng(std::uint64_t seed = 0x853c49e6748fea9bULL,
                 std::uint64_t stream = 0xda3e39cb94b95bdbULL) {
        state_ = 0;
        inc_ = (stream << 1u) | 1u;
        nextU32();
        state_ += seed;
        nextU32();
    }
    std::uint32_t nextU32() {
        const std::uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
        const auto rot = static_cast<std::uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }
    /// Uniform in [0, 1).
    double uniform() { return ldexp53(); }

  private:
    double ldexp53() {
        const std::uint64_t hi = nextU32() >> 5, lo = nextU32() >> 6;  // 27 + 26 bits
        return (static_cast<double>(hi) * 67108864.0 + static_cast<double>(lo)) *
               (1.0 / 9007199254740992.0);
    }
    std::uint64_t state_, inc_;
};

/// Mix two integers into a seed (SplitMix64 finaliser).
std::uint64_t hashSeed(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0);

/// Uniform point on a convex polygon (fan triangulation, area-weighted), from
/// two uniform numbers in [0,1).
class PolygonSampler {
  public:
    explicit PolygonSampler(std::span<const Vec3> poly);
    Vec3 sample(double u1, double u2) const;
    double area() const { return area_; }

  private:
    std::vector<Vec3> v_;
    std::vector<double> cdf_;  ///< cumulative fan-triangle areas, normalised
    double area_ = 0.0;
};

/// n stratified, jittered points on a convex polygon: the unit square is cut
/// into a k x m grid (k*m = n, as square as possible), one jittered sample
/// per cell, mapped through PolygonSampler.
void stratifiedPoints(const PolygonSampler& s, int n, Rng& rng, std::vector<Vec3>& out);

}  // namespace hrad
