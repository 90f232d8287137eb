// Camera images of a solution, by Embree primary rays.
#pragma once

#include <hrad/core/image.h>
#include <hrad/core/scene.h>
#include <hrad/core/tone_map.h>
#include <hrad/core/visibility.h>

#include <cstddef>
#include <functional>

namespace hrad {

/// Radiance leaving a surface point: B / pi for a diffuse radiosity solution.
using ShadeFn = std::function<Color(int patch, Vec3 point)>;

/// How pixels are sampled. A pixel takes `spp` stratified samples (a jittered
/// k x k grid, k = floor(sqrt(spp)), the rest uniform; 1 = the pixel centre).
/// Where those samples, tone-mapped, differ by more than `edgeContrast` in a
/// channel (an edge, typically of a saturating emitter), the pixel is sampled
/// afresh with `edgeSpp` stratified samples. Both images are box-filtered.
struct RenderSettings {
    int spp = 4;
    int edgeSpp = 64;                   ///< <= spp: no adaptive sampling
    double edgeContrast = 2.0 / 255.0;  ///< in display units [0,1]
    ToneMapping toneMapping;            ///< for the display image and the edge test
};

struct Rendering {
    Image radiance;  ///< mean radiance of the samples: the linear HDR image
    /// Mean of the tone-mapped samples (display-referred, [0,1]): edges of
    /// saturating emitters are anti-aliased here, where the mean radiance of
    /// a pixel a quarter covered by the light would still saturate.
    Image display;
    std::size_t edgePixels = 0;  ///< pixels sampled with edgeSpp
};

/// Render with a pinhole camera (`cam.verticalFovDeg`, aspect ratio from
/// cam.width / cam.height), rows in parallel; deterministic for any thread
/// count (each pixel's samples come from a generator seeded by the pixel).
/// One-sided patches seen from behind are passed through (so a camera outside
/// a closed room sees its inside); rays that leave the scene are black.
Rendering render(const Visibility& vis, const Camera& cam, const ShadeFn& shade,
                 const RenderSettings& settings);

/// The radiance image of `render` with `spp` samples per pixel and no
/// adaptive sampling.
Image renderImage(const Visibility& vis, const Camera& cam, const ShadeFn& shade, int spp = 1);

}  // namespace hrad
