// VTK XML output (and read-back for tests). VTK itself is confined to
// vtk_io.cpp; callers fill plain arrays.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/progress.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace hrad {

struct DataArray {
    std::string name;
    int components = 1;
    std::vector<double> values;  ///< size = components * tuples

    static DataArray scalar(std::string name, std::vector<double> v) {
        return {std::move(name), 1, std::move(v)};
    }
    static DataArray colors(std::string name, const std::vector<Color>& v);
    static DataArray vectors(std::string name, const std::vector<Vec3>& v);
};

/// Polygons or polylines with cell and point data, as in vtkPolyData.
struct PolyData {
    std::vector<Vec3> points;
    std::vector<std::uint32_t> offsets{0};  ///< cell c uses connectivity[offsets[c], offsets[c+1])
    std::vector<std::uint32_t> connectivity;
    bool lines = false;  ///< cells are polylines instead of polygons
    std::vector<DataArray> cellData;
    std::vector<DataArray> pointData;
    /// Cell arrays of strings (vtkStringArray), one string per cell: names
    /// ParaView can select by (the MGF/OBJ object path).
    std::vector<std::pair<std::string, std::vector<std::string>>> cellStrings;
    /// Field data: one string per name (run metadata: method, options, version, scene).
    std::vector<std::pair<std::string, std::string>> fieldData;

    std::size_t cellCount() const { return offsets.size() - 1; }
    void addCell(std::initializer_list<std::uint32_t> ids);
    template <class It>
    void addCell(It first, It last) {
        connectivity.insert(connectivity.end(), first, last);
        offsets.push_back(static_cast<std::uint32_t>(connectivity.size()));
    }
};

/// Write .vtp (binary appended, LZ4-compressed). `progress`, when given,
/// advances by the file's cell count over the write.
void writeVtp(const std::filesystem::path& path, const PolyData& data,
              ProgressReporter* progress = nullptr);
PolyData readVtp(const std::filesystem::path& path);

/// A multiblock file listing .vtp files by block name (paths relative to the .vtm).
void writeVtm(const std::filesystem::path& path,
              const std::vector<std::pair<std::string, std::string>>& blocks);
/// A ParaView collection: (time step, file) pairs (paths relative to the .pvd).
void writePvd(const std::filesystem::path& path,
              const std::vector<std::pair<double, std::string>>& steps);

}  // namespace hrad
