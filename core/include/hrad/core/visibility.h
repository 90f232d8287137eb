// Ray visibility over all patches of a scene, through one Embree 3 scene.
// Embree is confined to visibility.cpp.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>

namespace hrad {

/// A shadow-ray query between two surface points. The patches the points lie
/// on are never counted as blockers (pass -1 for a point on no patch).
struct SegmentQuery {
    Vec3 from;
    Vec3 to;
    int fromPatch = -1;
    int toPatch = -1;
};

struct RayHit {
    int patch = -1;  ///< -1: nothing hit
    double t = kInf;
    Vec3 point{0.0};
};

class Visibility {
  public:
    explicit Visibility(const Scene& scene);
    ~Visibility();
    Visibility(const Visibility&) = delete;
    Visibility& operator=(const Visibility&) = delete;

    /// True if something blocks the open segment from `q.from` to `q.to`.
    /// Both ends are moved towards each other by epsilon() so that rays
    /// leaving and reaching surfaces do not hit them.
    bool occluded(const SegmentQuery& q) const;
    /// Batched form of occluded(): blocked[i] = 1 if queries[i] is blocked.
    /// Uses Embree's stream interface in packets.
    void occluded(std::span<const SegmentQuery> queries, std::span<std::uint8_t> blocked) const;

    /// Nearest surface hit along a ray, ignoring patch `ignore`; `dir` need
    /// not be normalised, `t` is in units of |dir|.
    RayHit intersect(Vec3 origin, Vec3 dir, int ignore = -1, double tMax = kInf) const;

    /// Ray offset used at both ends of a segment: 1e-6 of the scene diameter.
    double epsilon() const { return epsilon_; }
    std::uint64_t raysCast() const { return rays_.load(std::memory_order_relaxed); }
    void resetRayCount() { rays_ = 0; }
    const Scene& scene() const { return scene_; }

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    const Scene& scene_;
    double epsilon_;
    mutable std::atomic<std::uint64_t> rays_{0};
};

}  // namespace hrad
