// Evaluating higher-order output (lagrange_vtu.h) at a point of a patch: the
// Lagrange interpolant of the cell that holds it, as ParaView draws it. The
// nodes of a Galerkin basis's cells sit on the lattice of its own
// parameters, so the interpolant is the basis's polynomial exactly.
#pragma once

#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/scene.h>

#include <cstddef>
#include <optional>
#include <vector>

namespace hrad {

class LagrangeField {
public:
    /// The cells of `mesh` by their cell data `patch_id` and point data
    /// `radiosity`. Throws Error if either is missing or a patch id is out
    /// of range, or for a degree outside 1..3. Keeps a reference to `scene`.
    LagrangeField(const Scene& scene, const LagrangeMesh& mesh);

    /// Radiosity at (patch, uv), uv in the patch's frame: the interpolant of
    /// the cell holding uv (of the nearest one if none does, its parameters
    /// clamped to the cell); nothing if the patch has no cells.
    std::optional<Color> radiosity(int patch, Vec2 uv) const;
    bool covers(int patch) const;
    int degree() const { return degree_; }
    std::size_t cells(int patch) const;
    /// What a renderer that evaluates a cell's polynomial per pixel draws
    /// and reads (image.png's ray tracer does; a fragment shader would): the
    /// cell's own triangles (1 per Lagrange triangle, 2 per quad) and its
    /// nodes ((k+1)(k+2)/2 or (k+1)^2 colours for degree k).
    std::size_t triangles(int patch) const;
    std::size_t nodes(int patch) const;

private:
    struct Cell {
        bool quad = false;
        Vec2 corner[4];
        Vec2 lo, hi;          ///< bounding box in the patch frame
        std::size_t coef = 0; ///< first of its monomial coefficients in coef_
    };
    struct PatchCells {
        std::vector<int> cells;
        Vec2 lo{0.0}, hi{0.0};
        int nx = 0, ny = 0;
        std::vector<std::vector<int>> bucket;  ///< nx * ny, cells overlapping each
        std::size_t triangles = 0, nodes = 0;
    };
    Vec2 param(const Cell& c, Vec2 uv) const;
    bool inside(const Cell& c, Vec2 st) const;
    Color evaluate(const Cell& c, Vec2 st) const;

    const Scene* scene_;
    int degree_ = 1;
    std::vector<Cell> cells_;
    std::vector<Color> coef_;
    std::vector<PatchCells> patches_;
};

}  // namespace hrad
