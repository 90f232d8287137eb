// Uniform subdivision of every patch into elements before any radiosity is
// computed: the classical mesh (Cohen and Wallace 1993, ch. 8) and the
// baseline that every adaptive result is compared against.
#pragma once

#include <hrad/core/option_fields.h>
#include <hrad/core/scene.h>

#include <array>
#include <cstdint>
#include <vector>

namespace hrad {

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

struct UniformMeshOptions {
    /// Largest element edge, as a fraction of the scene diameter; 0 = use
    /// `elementsPerPatch`.
    double maxEdgeRelative = 0.0;
    /// Largest element edge in scene units; overrides maxEdgeRelative when > 0.
    double maxEdge = 0.0;
    /// Target element count per patch when no edge length is given: quads get
    /// a k x k grid with k = round(sqrt(n)), triangles 4^l >= n pieces.
    int elementsPerPatch = 16;
    /// The mesh is refused up front, with the count it would need, beyond
    /// this many elements (every method on it stores per-element arrays).
    std::size_t maxElements = 10'000'000;

    /// The mesh resolution, for stats.json (fieldsJson); the command line
    /// declares these names itself, with the method's default.
    template <class V>
    void fields(V&& v) {
        v(maxEdgeRelative, {.name = "max-edge-relative", .shared = true});
        v(maxEdge, {.name = "max-edge", .shared = true});
        v(elementsPerPatch, {.name = "elements-per-patch", .shared = true});
    }
};

#pragma GCC diagnostic pop

/// A flat-array mesh of elements (triangles or quads), each a planar convex
/// polygon inside one patch. Vertices are shared within a smoothing group
/// (coplanar patches of one material): corners at the same point (within
/// 1e-9 of the diameter) have one index (VertexWelder, vertex_weld.h),
/// so vertex values have no cracks inside a surface, while creases and the
/// edges of emitters stay sharp.
struct UniformMesh {
    std::vector<Vec3> vertices;
    std::vector<std::uint32_t> cornerOffset;  ///< element e's corners: [off[e], off[e+1])
    std::vector<std::uint32_t> corners;       ///< vertex indices, counter-clockwise
    std::vector<int> patch;                   ///< owning patch per element
    std::vector<double> area;
    std::vector<Vec3> centroid;

    /// Per patch, its elements are [patchFirst[p], patchFirst[p+1]) and laid
    /// out so that locate() can find one in O(1): a grid of `gridU x gridV`
    /// cells for quads, `levels` of 4-way splits of each of `triangles` for
    /// triangles and triangulated polygons.
    std::vector<std::uint32_t> patchFirst;
    struct PatchLayout {
        int kind = 0;  ///< 0 grid over a quad, 1 regular splits of fan triangles
        int gridU = 1, gridV = 1;
        int levels = 0;
        int triangles = 1;
    };
    std::vector<PatchLayout> layout;

    std::size_t size() const { return patch.size(); }
    int cornerCount(std::size_t e) const { return int(cornerOffset[e + 1] - cornerOffset[e]); }
    /// Element corners as points (copied).
    std::vector<Vec3> polygon(std::size_t e) const;
    /// The element of patch `p` that contains `x` (a point on the patch).
    int locate(const Scene& scene, int p, Vec3 x) const;

    /// Area-weighted average of the incident elements' values at each vertex.
    std::vector<Color> vertexValues(std::span<const Color> elementValues) const;
};

/// Per patch, its smoothing group: patches of one material in one plane
/// (normals within 1e-9, each patch's origin within tolRelative of the
/// scene diameter of the plane of its group's first patch) share a group;
/// vertex values are averaged within a group only, so that creases and the
/// edges of emitters stay sharp.
std::vector<int> smoothingGroups(const Scene& scene, double tolRelative = 1e-9);

UniformMesh buildUniformMesh(const Scene& scene, const UniformMeshOptions& opts);

/// The scene's patches themselves as a one-element-per-patch mesh.
UniformMesh patchMesh(const Scene& scene);

}  // namespace hrad
