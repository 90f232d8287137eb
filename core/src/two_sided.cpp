#include <hrad/core/log.h>
#include <hrad/core/two_sided.h>

#include <algorithm>
#include <vector>

namespace hrad {

int splitTwoSidedSurfaces(Scene& scene) {
    const int n = int(scene.patches.size());
    int added = 0;
    for (int p = 0; p < n; ++p) {
        if (!scene.material(scene.patches[p]).twoSided) continue;
        // Reversed about the first vertex: the back's frame has the same origin.
        std::vector<Vec3> v(scene.patches[p].vertices.rbegin(), scene.patches[p].vertices.rend());
        std::rotate(v.rbegin(), v.rbegin() + 1, v.rend());
        const int b =
            scene.addPatch(std::move(v), scene.patches[p].material, scene.patches[p].group);
        Patch& front = scene.patches[p];
        Patch& back = scene.patches[b];
        back.sourceLine = front.sourceLine;
        back.sourceFile = front.sourceFile;
        back.sourceInclude = front.sourceInclude;
        back.twin = p;
        back.back = true;
        front.twin = b;
        ++added;
    }
    for (Material& m : scene.materials) m.twoSided = false;
    if (added > 0)
        log().info("{} two-sided patches: each side is a patch of its own ({} patches)", added,
                   scene.patches.size());
    return added;
}

}  // namespace hrad
