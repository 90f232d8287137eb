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

/// `emitters` are the traced emitter patches; indices into it name them.
FeatureEmitters selectFeatureEmitters(const Scene& scene, const SceneTopology& topo,
                                      std::span<const int> emitters,
                                      const DiscontinuityOptions& options);

/// D1/D2 segments cast by emitter patch `emitter`: builds its VE and EV wedges
/// and traces their visible parts onto the receivers, at the features whose
/// selection lists it as `emitterIndex`.
void traceEmitterWedges(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh,
                        int emitter, int emitterIndex, const FeatureEmitters& selection,
                        const DiscontinuityOptions& options, double tol,
                        std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                        DiscontinuityStats& stats, ProgressReporter& report);

}  // namespace hrad::dm
