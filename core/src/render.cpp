// Camera images of a solution: a pinhole camera, primary rays through Embree
// (via Visibility::intersect), rows in parallel with TBB.
#include <hrad/core/render.h>
#include <hrad/core/sampling.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace hrad {

namespace {

// One-sided surfaces seen from behind are skipped (the ray continues through
// them), so a default camera outside a closed room sees its inside; a camera
// inside a room never meets a back face anyway.
constexpr int kMaxBackFaces = 16;

Color trace(const Visibility& vis, Vec3 origin, Vec3 dir, const ShadeFn& shade) {
    const Scene& scene = vis.scene();
    int ignore = -1;
    for (int k = 0; k <= kMaxBackFaces; ++k) {
        const RayHit hit = vis.intersect(origin, dir, ignore);
        if (hit.patch < 0) return Color(0.0);
        const Patch& p = scene.patches[hit.patch];
        if (glm::dot(dir, p.normal()) < 0.0 || scene.material(p).twoSided)
            return shade(hit.patch, hit.point);
        origin = hit.point;
        ignore = hit.patch;
    }
    return Color(0.0);
}

}  // namespace

Image renderImage(const Visibility& vis, const Camera& cam, const ShadeFn& shade, int spp) {
    const int w = std::max(cam.width, 1), h = std::max(cam.height, 1);
    spp = std::max(spp, 1);
    Image img(w, h);

    // Pinhole: vertical field of view, aspect ratio from the resolution.
    const Vec3 forward = glm::normalize(cam.target - cam.position);
    Vec3 right = glm::cross(forward, cam.up);
    if (glm::length(right) < 1e-12) right = glm::cross(forward, Vec3(1, 0, 0));
    if (glm::length(right) < 1e-12) right = glm::cross(forward, Vec3(0, 0, 1));
    right = glm::normalize(right);
    const Vec3 up = glm::cross(right, forward);
    const double tanHalf = std::tan(0.5 * cam.verticalFovDeg * kPi / 180.0);
    const double aspect = double(w) / double(h);

    auto ray = [&](double px, double py) {
        const double sx = (2.0 * px / w - 1.0) * tanHalf * aspect;
        const double sy = (1.0 - 2.0 * py / h) * tanHalf;
        return glm::normalize(forward + sx * right + sy * up);
    };

    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                // The first sample is the pixel centre; the others jittered
                // uniformly, from a generator seeded by the pixel, so the
                // image does not depend on the thread count.
                Color sum = trace(vis, cam.position, ray(x + 0.5, y + 0.5), shade);
                Rng rng(hashSeed(std::uint64_t(x), std::uint64_t(y)));
                for (int s = 1; s < spp; ++s) {
                    const double jx = rng.uniform(), jy = rng.uniform();
                    sum += trace(vis, cam.position, ray(x + jx, y + jy), shade);
                }
                img.at(x, y) = sum / double(spp);
            }
        }
    });
    return img;
}

}  // namespace hrad
