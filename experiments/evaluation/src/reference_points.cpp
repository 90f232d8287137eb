#include <hrad/core/error.h>
#include <hrad/evaluation/reference_points.h>

namespace hrad::evaluation {
using namespace hrad::solvers;

std::vector<SurfacePoint> readSurfacePoints(const Csv& csv, const std::string& file,
                                            const Scene& scene) {
    const char* names[6] = {"x", "y", "z", "nx", "ny", "nz"};
    int col[6];
    for (int k = 0; k < 6; ++k) col[k] = csv.column(names[k], file);
    std::vector<SurfacePoint> pts;
    pts.reserve(csv.rows.size());
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        double v[6];
        for (int k = 0; k < 6; ++k)
            v[k] = csvNumber(csv.rows[r][col[k]], file, csv.lines[r], names[k]);
        const Vec3 x(v[0], v[1], v[2]), n(v[3], v[4], v[5]);
        if (glm::length(n) == 0) throw InputError(file, csv.lines[r], "the normal is zero");
        const int patch = findPatch(scene, x, glm::normalize(n));
        if (patch < 0)
            throw InputError(file, csv.lines[r],
                             "the point lies on no patch of the scene (position and normal must "
                             "match a surface)");
        pts.push_back({x, glm::normalize(n), patch});
    }
    return pts;
}

PointValues evaluateAt(const Scene& scene, const MeshSolution& sol,
                       const std::vector<SurfacePoint>& points) {
    const SolutionField field(scene, sol);
    PointValues v;
    v.cell.reserve(points.size());
    v.vertex.reserve(points.size());
    for (const SurfacePoint& p : points) {
        v.cell.push_back(field.flat(p.patch, p.position));
        v.vertex.push_back(field.smooth(p.patch, p.position));
    }
    return v;
}

ReferenceInput referenceFromCsv(const Scene& scene, const std::string& file) {
    const Csv csv = readCsv(file);
    ReferenceInput in;
    in.file = file;
    in.points = readSurfacePoints(csv, file, scene);
    const char* names[3] = {"B_r", "B_g", "B_b"};
    int col[3];
    for (int k = 0; k < 3; ++k) col[k] = csv.column(names[k], file);
    if (csv.rows.empty())
        throw InputError(file, csv.headerLine,
                         "a header and no rows: an error over no points is undefined");
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        double v[3];
        for (int k = 0; k < 3; ++k)
            v[k] = csvNumber(csv.rows[r][col[k]], file, csv.lines[r], names[k]);
        in.values.emplace_back(v[0], v[1], v[2]);
    }
    return in;
}

}  // namespace hrad::evaluation
