// Camera images of a solution: a pinhole camera, primary rays through Embree
// (via Visibility::intersect), rows in parallel with TBB, stratified samples
// and more of them on edges.
#include <hrad/core/render.h>
#include <hrad/core/sampling.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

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

Rendering render(const Visibility& vis, const Camera& cam, const ShadeFn& shade,
                 const RenderSettings& settings) {
    const int w = std::max(cam.width, 1), h = std::max(cam.height, 1);
    const int spp = std::max(settings.spp, 1);
    const int edgeSpp = std::max(settings.edgeSpp, spp);
    Rendering out;
    out.radiance = Image(w, h);
    out.display = Image(w, h);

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

    // n stratified samples of pixel (x, y): radiance and tone-mapped sums,
    // and the per-channel range of the tone-mapped samples.
    struct Samples {
        Color radiance{0.0}, display{0.0}, lo{1.0}, hi{0.0};
    };
    auto sample = [&](int x, int y, int n, std::uint64_t pass) {
        Samples s;
        Rng rng(hashSeed(std::uint64_t(x), std::uint64_t(y), pass));
        const int k = n == 1 ? 0 : int(std::sqrt(double(n)));
        for (int i = 0; i < n; ++i) {
            double jx = 0.5, jy = 0.5;
            if (i < k * k) {
                jx = ((i % k) + rng.uniform()) / k;
                jy = ((i / k) + rng.uniform()) / k;
            } else if (n > 1) {
                jx = rng.uniform();
                jy = rng.uniform();
            }
            const Color l = trace(vis, cam.position, ray(x + jx, y + jy), shade);
            const Color d = settings.toneMapping.apply(l);
            s.radiance += l;
            s.display += d;
            s.lo = glm::min(s.lo, d);
            s.hi = glm::max(s.hi, d);
        }
        s.radiance /= double(n);
        s.display /= double(n);
        return s;
    };

    std::vector<unsigned char> edge(std::size_t(w) * h, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                Samples s = sample(x, y, spp, 0);
                const Color range = s.hi - s.lo;
                if (edgeSpp > spp && spp > 1 &&
                    std::max({range.x, range.y, range.z}) > settings.edgeContrast) {
                    s = sample(x, y, edgeSpp, 1);
                    edge[std::size_t(y) * w + x] = 1;
                }
                out.radiance.at(x, y) = s.radiance;
                out.display.at(x, y) = s.display;
            }
        }
    });
    for (unsigned char e : edge) out.edgePixels += e;
    return out;
}

Image renderImage(const Visibility& vis, const Camera& cam, const ShadeFn& shade, int spp) {
    RenderSettings s;
    s.spp = spp;
    s.edgeSpp = spp;
    return render(vis, cam, shade, s).radiance;
}

}  // namespace hrad
