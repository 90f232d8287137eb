// Higher-order output: VTK Lagrange cells (VTK_LAGRANGE_TRIANGLE and
// VTK_LAGRANGE_QUADRILATERAL) in a .vtu, so that ParaView draws a
// polynomial field with its own shape rather than interpolated vertex
// colours. Written by vtk_io.cpp (VTK stays there).
#pragma once

#include <hrad/core/vtk_io.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace hrad {

/// Lagrange cells of one degree. A triangle of degree p has (p+1)(p+2)/2
/// nodes, a quad (p+1)^2, in VTK's order: corners, then the nodes of each
/// edge in turn, then the interior ones (lagrangeQuadNode and
/// lagrangeTriangleNode give the index of a node of the regular grid).
struct LagrangeMesh {
    int degree = 1;
    std::vector<Vec3> points;
    std::vector<std::uint8_t> quad;         ///< per cell: 1 quad, 0 triangle
    std::vector<std::uint32_t> offsets{0};  ///< cell c's nodes [offsets[c], offsets[c+1])
    std::vector<std::uint32_t> connectivity;
    std::vector<DataArray> cellData, pointData;
    std::vector<std::pair<std::string, std::string>> fieldData;

    std::size_t cellCount() const { return offsets.size() - 1; }
};

/// VTK's index of node (i, j), 0 <= i, j <= p, of a degree-p Lagrange quad
/// whose node (i, j) sits at parameters (-1 + 2i/p, -1 + 2j/p).
int lagrangeQuadNode(int i, int j, int p);
/// VTK's index of node (i, j), i + j <= p, of a degree-p Lagrange triangle
/// whose node (i, j) sits at barycentric parameters (i/p, j/p) (p <= 3).
int lagrangeTriangleNode(int i, int j, int p);

/// Write `mesh` as a .vtu (binary appended, LZ4); throws Error on failure.
void writeLagrangeVtu(const std::filesystem::path& path, const LagrangeMesh& mesh);

}  // namespace hrad
