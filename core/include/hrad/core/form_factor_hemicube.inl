// Inline part of Hemicube: the per-pixel loop, templated on the hit callback
// so that callers pay no indirect call per pixel.
#pragma once

#include <hrad/core/polygon.h>
#include <hrad/core/visibility.h>

namespace hrad {

template <class F>
std::size_t Hemicube::cast(const Visibility& vis, Vec3 p, Vec3 n, int patch, F&& hit) const {
    const Frame f = Frame::fromNormal(p, n);
    const Vec3 origin = p + n * vis.epsilon();
    for (const Pixel& px : pixels_) {
        const Vec3 d = px.dir.x * f.u + px.dir.y * f.v + px.dir.z * f.n;
        const RayHit h = vis.intersect(origin, d, patch);
        if (h.patch >= 0) hit(h.patch, h.point, px.dff);
    }
    return pixels_.size();
}

}  // namespace hrad
