// ParaView output of discontinuity meshing (core/vtk_io.h data; the caller
// writes it with writeVtp).
#pragma once

#include <hrad/core/vtk_io.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/discontinuity/dm_mesh.h>

namespace hrad::dm {

/// discontinuities.vtp: one line cell per segment, cell data `order`,
/// `emitter_id`, `occluder_id`, `patch_id`, `kind` (0 contact, 1 intersection,
/// 2 VE, 3 EV).
PolyData discontinuityPolyData(const DiscontinuitySet& set);

/// dm_mesh.vtp: the display mesh's triangles, cell data `patch_id`.
PolyData displayMeshPolyData(const DisplayMesh& mesh);

}  // namespace hrad::dm
