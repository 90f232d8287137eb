// Internal to hrad::discontinuity: the stages of computeDiscontinuities().
#pragma once

#include <hrad/discontinuity/discontinuity.h>

#include "topology.h"

#include <span>

namespace hrad::dm {

/// D0 segments of every patch (contacts and intersection lines).
void findContacts(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh, double tol,
                  std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                  DiscontinuityStats& stats, ProgressReporter& report);

/// Emitter patches of one material joined by shared (welded) edges: a
/// tessellated sphere or cylinder lamp, or a light split into triangles.
/// Its facets have one radiance, so only the outline of their union, as seen
/// along each line, bounds a shadow: an edge between two facets that both
/// face a point (or both face away) is no visual event there, and the
/// wedges are cast by the luminaire's silhouette features alone
/// (traceLuminaireWedges), not by every facet.
struct Luminaire {
    std::vector<int> patches;  ///< its emitter patches, brightest first
    double power = 0.0;        ///< sum of luminance(exitance) * area
    /// Welded vertices and edges of its facets (SceneTopology ids), with the
    /// facets of the luminaire on each.
    std::vector<int> vertices, edges;
    std::vector<std::vector<int>> vertexFacets, edgeFacets;

    /// Emitter-feature pairs its wedge phase visits: each of its vertices
    /// with every welded edge (VE), each of its edges with every welded
    /// vertex (EV).
    std::uint64_t features(const SceneTopology& topo) const;
};

/// The luminaires of `emitters` (patch ids), brightest first (by power;
/// ties keep the order of `emitters`). `luminaireOf` gets, per patch, the
/// index of its luminaire or -1.
std::vector<Luminaire> groupLuminaires(const Scene& scene, const SceneTopology& topo,
                                       std::span<const int> emitters,
                                       std::vector<int>& luminaireOf);

/// Per occluder feature (welded edge or vertex), the emitters whose wedges
/// it casts (wedge_selection.cpp): the one that lights it most, and up to
/// DiscontinuityOptions::emittersPerFeature - 1 more that each give it at
/// least DiscontinuityOptions::emitterShare of the unoccluded direct light
/// of all emitters (emitterReach). Empty (perFeature 0): all of them.
struct FeatureEmitters {
    int perFeature = 0;
    std::vector<int> edges, vertices;  ///< perFeature emitter indices each, -1 padded

    bool edge(std::size_t e, int emitterIndex) const;
    bool vertex(std::size_t v, int emitterIndex) const;
};

/// An upper estimate of the point factor from x (facing the emitter) to
/// emitter patch `emitter`: its area over pi r^2 + area, times its cosine
/// towards x (0 behind it unless two-sided).
double emitterReach(const Patch& emitter, bool twoSided, Vec3 x);

/// `luminaires` are the traced sources; indices into it name them. A
/// luminaire lights a point by the sum of its facets' emitterReach.
FeatureEmitters selectFeatureEmitters(const Scene& scene, const SceneTopology& topo,
                                      std::span<const Luminaire> luminaires,
                                      const DiscontinuityOptions& options);

/// D1/D2 segments cast by emitter patch `emitter`: builds its VE and EV wedges
/// and traces their visible parts onto the receivers, at the features whose
/// selection lists it as `emitterIndex`.
void traceEmitterWedges(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh,
                        int emitter, int emitterIndex, const FeatureEmitters& selection,
                        const DiscontinuityOptions& options, double tol,
                        std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                        DiscontinuityStats& stats, ProgressReporter& report);

/// D1/D2 segments cast by a luminaire of several facets: VE wedges from a
/// luminaire vertex through an occluder edge, kept on the lines along which
/// that vertex lies on the luminaire's outline (its facets there face the
/// line both ways, or it is on the luminaire's boundary with a facet facing
/// the line), and EV wedges from a luminaire edge through an occluder
/// vertex, where that edge is on the outline seen from the vertex. For a
/// convex luminaire these are exactly the visual events of the union of its
/// facets; events of a non-convex luminaire hiding part of itself (EEE) are
/// not generated. `luminaireOf` (groupLuminaires) keeps its own features
/// from casting wedges.
void traceLuminaireWedges(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh,
                          const Luminaire& luminaire, std::span<const int> luminaireOf,
                          int emitterIndex, const FeatureEmitters& selection,
                          const DiscontinuityOptions& options, double tol,
                          std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                          DiscontinuityStats& stats, ProgressReporter& report);

}  // namespace hrad::dm
