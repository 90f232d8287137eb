#include <hrad/core/error.h>
#include <hrad/core/scene.h>

namespace hrad {

int Scene::addPatch(std::vector<Vec3> vertices, int material, int group) {
    HRAD_ASSERT(vertices.size() >= 3, "patch with {} vertices", vertices.size());
    Patch p;
    const Vec3 n = newellNormal(vertices);
    const double len = glm::length(n);
    HRAD_ASSERT(len > 0.0, "degenerate patch");
    p.frame = Frame::fromNormal(vertices[0], n / len, vertices[1] - vertices[0]);
    // Project onto the plane so that every later computation sees an exactly
    // planar polygon (the loader has already bounded the deviation).
    const Vec3 c = [&] {
        Vec3 s(0.0);
        for (const Vec3& v : vertices) s += v;
        return s / double(vertices.size());
    }();
    p.frame.origin = vertices[0] - glm::dot(vertices[0] - c, p.frame.n) * p.frame.n;
    for (Vec3& v : vertices) v -= glm::dot(v - p.frame.origin, p.frame.n) * p.frame.n;
    p.local.reserve(vertices.size());
    for (const Vec3& v : vertices) p.local.push_back(p.frame.toLocal(v));
    p.vertices = std::move(vertices);
    p.area = polygonArea(p.vertices);
    p.centroid = polygonCentroid(p.vertices);
    p.material = material;
    p.group = group;
    patches.push_back(std::move(p));
    return int(patches.size()) - 1;
}

Bounds3 Scene::bounds() const {
    Bounds3 b;
    for (const Patch& p : patches)
        for (const Vec3& v : p.vertices) b.extend(v);
    return b;
}

Color Scene::emittedPower() const {
    Color s(0.0);
    for (const Patch& p : patches) s += materials[p.material].exitance() * p.area;
    return s;
}

bool Scene::hasEmitter() const {
    for (const Patch& p : patches)
        if (materials[p.material].isEmitter()) return true;
    return false;
}

Camera Scene::defaultCamera() const {
    const Bounds3 b = bounds();
    Camera cam;
    const Vec3 c = b.center();
    const double r = 0.5 * b.diagonal();
    cam.target = c;
    cam.up = Vec3(0, 1, 0);
    cam.verticalFovDeg = 40.0;
    const double dist = r / std::tan(0.5 * cam.verticalFovDeg * kPi / 180.0);
    cam.position = c + Vec3(0, 0, -dist);
    return cam;
}

void scaleScene(Scene& scene, double factor) {
    for (Patch& p : scene.patches) {
        for (Vec3& v : p.vertices) v *= factor;
        for (Vec2& q : p.local) q *= factor;
        p.frame.origin *= factor;
        p.centroid *= factor;
        p.area *= factor * factor;
    }
    if (scene.camera) {
        scene.camera->position *= factor;
        scene.camera->target *= factor;
    }
}

}  // namespace hrad
