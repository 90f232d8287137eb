// Internal to hrad::discontinuity: the stages of computeDiscontinuities().
#pragma once

#include <hrad/discontinuity/discontinuity.h>

#include "topology.h"

namespace hrad::dm {

/// D0 segments of every patch (contacts and intersection lines).
void findContacts(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh, double tol,
                  std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                  DiscontinuityStats& stats, ProgressReporter& report);

/// D1/D2 segments cast by emitter patch `emitter`: builds its VE and EV wedges
/// and traces their visible parts onto the receivers.
void traceEmitterWedges(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh,
                        int emitter, const DiscontinuityOptions& options, double tol,
                        std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                        DiscontinuityStats& stats, ProgressReporter& report);

}  // namespace hrad::dm
