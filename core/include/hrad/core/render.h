// Camera images of a solution, by Embree primary rays.
#pragma once

#include <hrad/core/image.h>
#include <hrad/core/scene.h>
#include <hrad/core/visibility.h>

#include <functional>

namespace hrad {

/// Radiance leaving a surface point: B / pi for a diffuse radiosity solution.
using ShadeFn = std::function<Color(int patch, Vec3 point)>;

/// Render with one ray per pixel centre and `spp` jittered rays in total per
/// pixel (1 = centre only), rows in parallel; deterministic. Pinhole camera
/// with `cam.verticalFovDeg`, aspect ratio from cam.width / cam.height.
/// One-sided patches seen from behind are passed through (so a camera outside
/// a closed room sees its inside); rays that leave the scene are black.
Image renderImage(const Visibility& vis, const Camera& cam, const ShadeFn& shade, int spp = 1);

}  // namespace hrad
