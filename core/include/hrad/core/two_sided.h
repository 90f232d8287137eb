// Two-sided surfaces as two one-sided patches back to back, so that each side
// has its own radiosity: light arriving at the back is reflected from the
// back only, as in RenderPark and Radiance.
#pragma once

#include <hrad/core/scene.h>

namespace hrad {

/// Give every patch of a two-sided material a twin: the same polygon with its
/// vertex order reversed (normal negated), appended after all patches in the
/// order of the patches it doubles, with the material, object and source line
/// of its front. Patch::twin links the two and Patch::back marks the added
/// one; every material is one-sided afterwards. A two-sided emitter emits
/// its radiance from both sides. Front patches keep their indices. Returns
/// the number of patches added; a scene without two-sided materials is left
/// as it is.
int splitTwoSidedSurfaces(Scene& scene);

/// The patch of the pair that stands for both sides where a side does not
/// matter (visibility): the front; `p` itself without a twin.
inline int surfaceOf(const Scene& scene, int p) {
    return p >= 0 && scene.patches[p].back ? scene.patches[p].twin : p;
}

}  // namespace hrad
