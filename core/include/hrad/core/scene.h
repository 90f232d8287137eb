// The scene model: patches (planar polygons with a frame), materials, emitters,
// and an optional camera. Everything downstream reads this and nothing else.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/polygon.h>

#include <optional>
#include <string>
#include <vector>

namespace hrad {

/// Diffuse material. `emission` is emitted radiance (MTL Ke); the emitted
/// exitance is pi * emission.
struct Material {
    std::string name;
    Color reflectance{0.0};  ///< diffuse reflectance, each channel in [0,1)
    Color emission{0.0};     ///< emitted radiance Le (W/sr/m^2)
    /// Surfaces are one-sided unless set. A scene prepared for solving has
    /// none: splitTwoSidedSurfaces() gives each side its own patch.
    bool twoSided = false;

    Color exitance() const { return kPi * emission; }
    bool isEmitter() const { return emission.x > 0 || emission.y > 0 || emission.z > 0; }
};

/// A planar convex polygon of the scene: the unit of visibility, of element
/// trees and of discontinuity meshing. Concave input polygons are split into
/// convex pieces (triangles) when loaded.
struct Patch {
    std::vector<Vec3> vertices;  ///< counter-clockwise about `frame.n`
    Frame frame;                 ///< origin at the first vertex, u along the first edge
    std::vector<Vec2> local;     ///< vertices in `frame`
    double area = 0.0;
    Vec3 centroid{0.0};
    int material = -1;
    int group = -1;       ///< index into Scene::groups (OBJ o/g name)
    int sourceLine = 0;   ///< line of the OBJ face it came from
    int sourceFile = -1;  ///< index into Scene::files
    /// Index into Scene::includeChains when the face was read from an
    /// included file (MGF 'i'), -1 otherwise: which instance of the file it
    /// is when the same file is included more than once.
    int sourceInclude = -1;
    /// The other side of a two-sided surface (splitTwoSidedSurfaces()): the
    /// patch back to back with this one, or -1. `back` marks the side added
    /// for the surface's back.
    int twin = -1;
    bool back = false;

    Vec3 normal() const { return frame.n; }
};

struct Camera {
    Vec3 position{0, 0, 1};
    Vec3 target{0, 0, 0};
    Vec3 up{0, 1, 0};
    double verticalFovDeg = 40.0;
    int width = 512;
    int height = 512;
};

struct Scene {
    std::vector<Patch> patches;
    std::vector<Material> materials;
    std::vector<std::string> groups;
    std::vector<std::string> files;  ///< files the scene was read from
    /// Include chains of Patch::sourceInclude, innermost first, as
    /// "included from y.mgf:3, from z.mgf:1".
    std::vector<std::string> includeChains;
    /// MTL files read so far (canonical paths): a library named by several
    /// meshes is read once.
    std::vector<std::string> materialFiles;
    std::optional<Camera> camera;
    std::vector<std::string> warnings;  ///< legal but odd input, already logged

    const Material& material(const Patch& p) const { return materials[p.material]; }
    Color reflectance(int patch) const { return materials[patches[patch].material].reflectance; }
    Color exitance(int patch) const { return materials[patches[patch].material].exitance(); }
    Bounds3 bounds() const;
    /// Length of the bounding-box diagonal: the scale that every relative
    /// tolerance in the project is taken against.
    double diameter() const { return bounds().diagonal(); }
    /// Total emitted power, per channel: sum of exitance * area.
    Color emittedPower() const;
    bool hasEmitter() const;
    /// A camera that sees the whole scene, if the scene names none.
    Camera defaultCamera() const;

    /// Add a convex planar polygon; computes frame, local coordinates, area.
    int addPatch(std::vector<Vec3> vertices, int material, int group = -1);
};

/// Uniform scaling of all coordinates (used by the unit-invariance tests).
void scaleScene(Scene& scene, double factor);

}  // namespace hrad
