// Reading higher-order output back (lagrange_vtu.h), for tests and tools
// that check what ParaView will be given. Implemented in vtk_io.cpp.
#pragma once

#include <hrad/core/lagrange_vtu.h>

#include <filesystem>

namespace hrad {

/// Read a .vtu of Lagrange cells through VTK's reader (the degree from the
/// cells' node counts); throws Error naming the file on a missing file, a
/// cell that is not a Lagrange triangle or quad, or cells of different
/// degrees.
LagrangeMesh readLagrangeVtu(const std::filesystem::path& path);

}  // namespace hrad
