// Which discontinuity segments the display mesh of hierarchical-dm keeps: a
// display mesh sized by the solution, not by how many wedges cross a patch.
//
// Every D0 segment (contacts, intersections) is kept: radiosity jumps there.
// A D1 or D2 segment bounds a shadow the solution has only where the
// solved radiosity changes across it; the hierarchy's tree is split along
// every segment's line before refinement, so the leaves on either side of a
// segment hold the solution there. A D1/D2 segment is kept when, at one of
// its quarter points, the luminance of the leaves on its two sides differs
// by more than `jump` times the larger of the two (and of a quarter of the
// patch's mean, so that faint shadows in dark corners do not count as
// sharp); the others are dropped, so linear interpolation between gathered
// vertices carries the smooth variation there (Lischinski, Tampieri and
// Greenberg 1993 keep the discontinuities of the light that matters).
#pragma once

#include <hrad/discontinuity/discontinuity.h>

#include <cstdint>

namespace hrad::hierarchy {
class HierarchicalSolver;
}

namespace hrad::methods {

struct DisplaySegmentCounts {
    std::int64_t kept = 0;
    std::int64_t dropped = 0;
};

/// `set` with the D1/D2 segments dropped whose radiosity jump in `solver`'s
/// solution is at most `jump` (relative; 0 keeps every segment).
dm::DiscontinuitySet selectDisplaySegments(const Scene& scene, const dm::DiscontinuitySet& set,
                                           const hierarchy::HierarchicalSolver& solver, double jump,
                                           DisplaySegmentCounts& counts);

}  // namespace hrad::methods
