#include <hrad/discontinuity/dm_output.h>

namespace hrad::dm {

PolyData discontinuityPolyData(const DiscontinuitySet& set) {
    PolyData pd;
    pd.lines = true;
    std::vector<double> order, emitter, occluder, patch, kind;
    for (const auto& segs : set.perPatch)
        for (const auto& s : segs) {
            const auto i = std::uint32_t(pd.points.size());
            pd.points.push_back(s.a3);
            pd.points.push_back(s.b3);
            pd.addCell({i, i + 1});
            order.push_back(s.order);
            emitter.push_back(s.emitter);
            occluder.push_back(s.occluder);
            patch.push_back(s.patch);
            kind.push_back(int(s.kind));
        }
    pd.cellData.push_back(DataArray::scalar("order", std::move(order)));
    pd.cellData.push_back(DataArray::scalar("emitter_id", std::move(emitter)));
    pd.cellData.push_back(DataArray::scalar("occluder_id", std::move(occluder)));
    pd.cellData.push_back(DataArray::scalar("patch_id", std::move(patch)));
    pd.cellData.push_back(DataArray::scalar("kind", std::move(kind)));
    return pd;
}

PolyData displayMeshPolyData(const DisplayMesh& mesh) {
    PolyData pd;
    pd.points = mesh.vertices;
    std::vector<double> patch;
    patch.reserve(mesh.triangles.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        pd.addCell({std::uint32_t(tri[0]), std::uint32_t(tri[1]), std::uint32_t(tri[2])});
        patch.push_back(mesh.trianglePatch[t]);
    }
    pd.cellData.push_back(DataArray::scalar("patch_id", std::move(patch)));
    return pd;
}

}  // namespace hrad::dm
