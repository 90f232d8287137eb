// A display mesh refined by the solution it shows: edges are bisected where
// the value gathered at their midpoint differs from the linear
// interpolation of their ends, as in the a posteriori refinement of
// Lischinski, Tampieri and Greenberg (1993, section 5) and the mesh
// refinement of Rivara (1984): a triangle with a split edge also splits its
// longest edge, so that angles stay bounded however deep the refinement
// goes.
#pragma once

#include <hrad/core/math.h>
#include <hrad/discontinuity/contact_split.h>

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace hrad::dm {

/// The value shown at a display vertex: its radiosity, and the parts of it
/// that the caller may interpolate instead of gathering (its indirect and
/// its direct irradiance), carried along for the caller.
struct DisplayValue {
    Color radiosity{0.0};
    Color indirect{0.0};
    Color direct{0.0};
};

/// A point where a value is asked: the midpoint of the edge (a, b) of the
/// mesh, with its gather point between those of a and b (so inside the
/// patch and on a's and b's side of every contact line).
struct EdgeMidpoint {
    int a = -1, b = -1;
    GatherPoint g;
};

/// Values at a batch of midpoints, written to `out` (same size); called
/// with the values of the mesh's vertices so far. Must not depend on the
/// batch's order or size beyond the midpoint itself, so that the mesh is
/// the same at any thread count.
using MidpointValues =
    std::function<void(std::span<const EdgeMidpoint>, std::span<const DisplayValue> vertexValues,
                       std::span<DisplayValue> out)>;

struct AdaptiveDisplayOptions {
    /// Split an edge whose midpoint value differs from its ends' mean by
    /// more than this fraction of the larger of the midpoint's luminance and
    /// `floorFraction` times the mesh's mean vertex luminance.
    double tolerance = 0.02;
    double floorFraction = 0.25;
    /// Edges shorter than this (absolute) are never split.
    double minEdge = 0.0;
    /// Most rounds of testing and splitting.
    int maxRounds = 8;
    /// Stop adding vertices beyond this many (the mesh's count included).
    std::int64_t maxVertices = 0;
};

struct AdaptiveDisplayStats {
    std::int64_t rounds = 0;
    std::int64_t midpointsTested = 0;  ///< values asked at edge midpoints
    std::int64_t edgesSplit = 0;       ///< split by the criterion
    std::int64_t closureSplits = 0;    ///< longest edges split to keep angles bounded
    std::int64_t verticesBefore = 0;
    std::int64_t vertices = 0;
    std::int64_t triangles = 0;
};

/// Refines `mesh` in place (vertices, patches, gather points, triangles;
/// new vertices are appended), with `values` the value at every vertex
/// (appended to with the new vertices'). Deterministic: edges are tested
/// and split in the order of their vertex ids.
AdaptiveDisplayStats refineDisplayByValues(ContactSplitMesh& mesh,
                                           std::vector<DisplayValue>& values,
                                           const AdaptiveDisplayOptions& options,
                                           const MidpointValues& evaluate);

/// Whether the edge (a, b) with midpoint value m is split: its linear
/// interpolation error against the tolerance (luminance).
bool interpolationErrorExceeds(const Color& a, const Color& b, const Color& m, double tolerance,
                               double floor);

}  // namespace hrad::dm
