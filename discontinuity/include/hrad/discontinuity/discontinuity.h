// Discontinuity segments of the radiosity function on every receiver patch:
// D0 at contacts and intersections, D1/D2 along the traces of the EV and VE
// critical surfaces ("wedges") between emitters and occluder silhouettes
// (Heckbert 1992, "Discontinuity meshing for radiosity"; Lischinski, Tampieri
// and Greenberg 1992, "Discontinuity meshing for accurate radiosity", and 1993,
// "Combining hierarchical radiosity and discontinuity meshing").
//
// This header is plain data and free functions; CGAL stays in the .cpp files.
// EEE events (three occluder edges) are not generated.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/progress.h>
#include <hrad/core/scene.h>

#include <cstdint>
#include <vector>

namespace hrad::dm {

/// One straight discontinuity on one receiver patch.
///
/// Feature ids, for welding endpoints by the geometry that produced them: a
/// vertex feature is a welded scene vertex (SceneTopology::vertex ids), an
/// edge feature is a welded scene edge (SceneTopology::edge ids).
///  - D0 contact (an edge of patch P lying on this patch): featureA = edge of P,
///    featureB = -1.
///  - D0 intersection (patch P passes through this patch): featureA = -1,
///    featureB = P.
///  - VE wedge: featureA = emitter vertex, featureB = occluder edge.
///  - EV wedge: featureA = emitter edge, featureB = occluder vertex.
struct DiscontinuitySegment {
    int patch = -1;         ///< receiver patch the segment lies on
    Vec2 a{0.0}, b{0.0};    ///< end points in the receiver's frame (Patch::frame)
    Vec3 a3{0.0}, b3{0.0};  ///< the same end points in world space
    int order = 0;  ///< 0 (contact/intersection), 1 (EV/VE with coplanar edges), 2 (generic EV/VE)
    int emitter = -1;   ///< emitter patch of the wedge; -1 for D0
    int occluder = -1;  ///< patch of the occluding feature; -1 for D0
    int featureA = -1;
    int featureB = -1;
    /// Feature keys of the end points a and b, for welding: an end where a
    /// line through an emitter vertex and an occluder vertex (a bound of
    /// both a VE and an EV wedge) meets the receiver has the key of that
    /// line, equal for every segment ending there; -1 for any other end.
    std::int64_t keyA = -1, keyB = -1;
    enum Kind : std::uint8_t { Contact, Intersection, VE, EV } kind = Contact;
    /// Significance used for ordering: the emitter's power (luminance of
    /// exitance times area) for D1/D2, +inf for D0.
    double significance = 0.0;

    double length() const { return glm::length(b3 - a3); }
};

/// Counters of one discontinuity computation (reported in stats.json).
struct DiscontinuityStats {
    std::int64_t emitters = 0;  ///< sources used: single emitter patches and luminaires
    /// Emitter patches traced as facets of a luminaire of several (emitter
    /// patches of one material joined by shared edges, as a tessellated
    /// sphere lamp): the wedges come from its outline, not from each facet.
    std::int64_t luminaireFacets = 0;
    std::int64_t wedgesBuilt = 0;  ///< VE + EV wedges that were traced
    std::int64_t wedgesVE = 0;
    std::int64_t wedgesEV = 0;
    std::int64_t wedgesCulled =
        0;  ///< feature pairs rejected (not a silhouette, behind the emitter)
    std::int64_t wedgesDegenerate =
        0;  ///< wedges skipped: apex collinear with the feature, face edge-on
    std::int64_t wedgesEmpty = 0;  ///< traced wedges that left no visible trace
    std::int64_t candidatesTested =
        0;  ///< receiver polygons intersected with a wedge plane in detail
    std::int64_t candidatesCulled = 0;  ///< polygons rejected by the bounding-box / BVH test
    /// Traces beyond the feature that entered the visibility sweep, and those
    /// left out of it before because nearer traces hide them everywhere.
    std::int64_t tracesSwept = 0;
    std::int64_t tracesHidden = 0;
    std::int64_t segmentsByOrder[3] = {0, 0, 0};
    std::int64_t segmentsSkipped = 0;  ///< shorter than the tolerance, or over the per-patch limit
    std::int64_t coplanarSkipped = 0;  ///< receivers lying in a wedge plane (trace undefined)
    /// Emitter-feature pairs left out because the emitter lights the feature
    /// too little (DiscontinuityOptions::emitterShare, emittersPerFeature).
    std::int64_t featuresUnselected = 0;
    double seconds = 0.0;
};

/// All segments, grouped by receiver patch.
struct DiscontinuitySet {
    std::vector<std::vector<DiscontinuitySegment>> perPatch;  ///< indexed by patch id
    DiscontinuityStats stats;

    std::int64_t segmentCount() const;
    /// All segments in one list (patch-major).
    std::vector<DiscontinuitySegment> all() const;
};

struct DiscontinuityOptions {
    bool contacts = true;  ///< D0 segments
    bool wedges = true;    ///< D1/D2 segments
    /// Use only the k sources of largest power; 0 = all. A source is an
    /// emitter patch, or a luminaire: the emitter patches of one material
    /// joined by shared edges (a tessellated lamp), whose power is their sum.
    int maxEmitters = 0;
    /// Wedges only from the emitters that light an occluder feature most: at
    /// each feature the brightest emitter (by its unoccluded point factor
    /// times its exitance), and up to emittersPerFeature - 1 more, each of
    /// which gives the feature at least emitterShare of the direct light of
    /// all emitters; emittersPerFeature 0 = every emitter at every feature.
    /// A scene of one emitter is unaffected.
    int emittersPerFeature = 4;
    double emitterShare = 0.05;
    /// Occluder edges shorter than this fraction of the scene diameter cast no
    /// wedges (0 = all edges).
    double minOccluderEdge = 0.0;
    /// Keep at most this many D1/D2 segments per patch, the most significant
    /// first (D0 segments are always kept); 0 = no limit.
    int maxSegmentsPerPatch = 0;
    /// Trace each wedge onto every polygon its bounding box and plane meet
    /// and sweep every trace, instead of only the polygons reaching into its
    /// pencil of lines and the traces not hidden behind nearer ones: the
    /// brute-force reference for checks; the segments are the same.
    bool exhaustiveTrace = false;
    /// Geometric tolerance relative to the scene diameter: welding, "lies on a
    /// plane", shortest segment kept.
    double relTolerance = 1e-7;
    /// Progress of the contact search (patches) and the wedge tracing
    /// (candidate occluder features, over all emitters).
    ProgressCallback progress = {};
};

/// Computes D0, D1 and D2 segments of `scene` (Heckbert 1992, sections 3-4).
/// Each receiver's segments are sorted by significance: D0 first, then by
/// emitter power, then by length.
DiscontinuitySet computeDiscontinuities(const Scene& scene,
                                        const DiscontinuityOptions& options = {});

/// Only the D0 segments (contacts and intersections).
DiscontinuitySet computeContacts(const Scene& scene, const DiscontinuityOptions& options = {});

/// A line in a patch's frame, for the element tree's 2D BSP: points x with
/// dot(normal, x) = offset; `normal` has unit length.
struct SupportingLine {
    Vec2 normal{0.0, 1.0};
    double offset = 0.0;
    int order = 0;
    double significance = 0.0;
    int segment = -1;  ///< index into DiscontinuitySet::perPatch[patch]

    double side(Vec2 x) const { return glm::dot(normal, x) - offset; }
};

/// The supporting lines of a patch's segments, most significant first (the
/// order of `set.perPatch[patch]`). Collinear repeats (within `relTolerance`
/// of the patch size) are merged into the first one.
std::vector<SupportingLine> supportingLines(const Scene& scene, const DiscontinuitySet& set,
                                            int patch, double relTolerance = 1e-7);

}  // namespace hrad::dm
