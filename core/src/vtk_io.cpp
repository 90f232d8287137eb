// VTK XML output and read-back. This is the only translation unit that
// includes VTK (docs/architecture.md: VTK only in vtk_io.cpp).
#include <hrad/core/error.h>
#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/lagrange_vtu_reader.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/vtk_io.h>

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace hrad {

DataArray DataArray::colors(std::string name, const std::vector<Color>& v) {
    DataArray a{std::move(name), 3, {}};
    a.values.reserve(3 * v.size());
    for (const Color& c : v) a.values.insert(a.values.end(), {c.x, c.y, c.z});
    return a;
}

DataArray DataArray::vectors(std::string name, const std::vector<Vec3>& v) {
    DataArray a{std::move(name), 3, {}};
    a.values.reserve(3 * v.size());
    for (const Vec3& c : v) a.values.insert(a.values.end(), {c.x, c.y, c.z});
    return a;
}

void PolyData::addCell(std::initializer_list<std::uint32_t> ids) {
    addCell(ids.begin(), ids.end());
}

namespace {

// Identifiers and counts are written as Int32 so that ParaView treats them as
// categories; everything else as Float64.
bool isIntegerName(const std::string& n) {
    auto endsWith = [&](const char* s) {
        const std::string suf(s);
        return n.size() >= suf.size() && n.compare(n.size() - suf.size(), suf.size(), suf) == 0;
    };
    return endsWith("_id") || endsWith("level") || n == "order" || n == "visibility" ||
           n == "links_gathered" || endsWith("_count");
}

bool allInt32(const std::vector<double>& v) {
    for (double x : v)
        if (!(x == std::floor(x)) || std::abs(x) > double(std::numeric_limits<int>::max()))
            return false;
    return true;
}

vtkSmartPointer<vtkDataArray> toVtk(const DataArray& a, std::size_t tuples,
                                    const std::string& where) {
    if (a.components < 1 || a.values.size() != tuples * std::size_t(a.components))
        throw Error(fmt::format("{} array '{}' has {} values, expected {} x {}", where, a.name,
                                a.values.size(), tuples, a.components));
    vtkSmartPointer<vtkDataArray> arr;
    if (isIntegerName(a.name) && a.components == 1 && allInt32(a.values)) {
        auto ia = vtkSmartPointer<vtkIntArray>::New();
        ia->SetNumberOfComponents(1);
        ia->SetNumberOfTuples(vtkIdType(tuples));
        for (std::size_t i = 0; i < tuples; ++i) ia->SetValue(vtkIdType(i), int(a.values[i]));
        arr = ia;
    } else {
        auto da = vtkSmartPointer<vtkDoubleArray>::New();
        da->SetNumberOfComponents(a.components);
        da->SetNumberOfTuples(vtkIdType(tuples));
        std::copy(a.values.begin(), a.values.end(), da->GetPointer(0));
        arr = da;
    }
    arr->SetName(a.name.c_str());
    return arr;
}

DataArray fromVtk(vtkDataArray* arr) {
    DataArray a;
    a.name = arr->GetName() ? arr->GetName() : "";
    a.components = arr->GetNumberOfComponents();
    const vtkIdType n = arr->GetNumberOfTuples();
    a.values.resize(std::size_t(n) * a.components);
    for (vtkIdType i = 0; i < n; ++i)
        for (int c = 0; c < a.components; ++c)
            a.values[std::size_t(i) * a.components + c] = arr->GetComponent(i, c);
    return a;
}

std::string xmlEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

}  // namespace

void writeVtp(const std::filesystem::path& path, const PolyData& data, ProgressReporter* progress) {
    const std::size_t nCells = data.cellCount();
    if (data.offsets.empty() || data.offsets.back() != data.connectivity.size())
        throw Error(fmt::format("{}: inconsistent cell offsets", path.string()));
    for (std::uint32_t id : data.connectivity)
        if (id >= data.points.size())
            throw Error(fmt::format("{}: cell references point {} of {}", path.string(), id,
                                    data.points.size()));

    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(vtkIdType(data.points.size()));
    for (std::size_t i = 0; i < data.points.size(); ++i)
        points->SetPoint(vtkIdType(i), data.points[i].x, data.points[i].y, data.points[i].z);

    vtkNew<vtkCellArray> cells;
    cells->AllocateExact(vtkIdType(nCells), vtkIdType(data.connectivity.size()));
    std::vector<vtkIdType> ids;
    for (std::size_t c = 0; c < nCells; ++c) {
        ids.assign(data.connectivity.begin() + data.offsets[c],
                   data.connectivity.begin() + data.offsets[c + 1]);
        cells->InsertNextCell(vtkIdType(ids.size()), ids.data());
    }

    vtkNew<vtkPolyData> pd;
    pd->SetPoints(points);
    if (data.lines)
        pd->SetLines(cells);
    else
        pd->SetPolys(cells);
    for (const DataArray& a : data.cellData)
        pd->GetCellData()->AddArray(toVtk(a, nCells, path.string() + ": cell"));
    for (const DataArray& a : data.pointData)
        pd->GetPointData()->AddArray(toVtk(a, data.points.size(), path.string() + ": point"));
    for (const auto& [name, values] : data.cellStrings) {
        if (values.size() != nCells)
            throw Error(fmt::format("{}: cell string array '{}' has {} values, expected {}",
                                    path.string(), name, values.size(), nCells));
        vtkNew<vtkStringArray> sa;
        sa->SetName(name.c_str());
        sa->SetNumberOfValues(vtkIdType(nCells));
        for (std::size_t c = 0; c < nCells; ++c) sa->SetValue(vtkIdType(c), values[c]);
        pd->GetCellData()->AddArray(sa);
    }
    for (const auto& [name, text] : data.fieldData) {
        vtkNew<vtkStringArray> a;
        a->SetName(name.c_str());
        a->InsertNextValue(text);
        pd->GetFieldData()->AddArray(a);
    }

    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetFileName(path.string().c_str());
    writer->SetInputData(pd);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();  // raw binary, not base64
    // LZ4 rather than zlib: a tenth of the time for about 1.5 times the
    // size (links.vtp of the Cornell box 0.09 s and 10.7 MB against 0.94 s
    // and 7.2 MB), and zlib's deflate was the longest serial part of a
    // run. ParaView and VTK read it since VTK 8.1.
    writer->SetCompressorTypeToLZ4();
    // The writer's progress (a fraction of the file) as cells written.
    struct Counted {
        ProgressReporter* report;
        std::uint64_t cells, reported = 0;
        void to(double fraction) {
            const auto now = std::uint64_t(std::clamp(fraction, 0.0, 1.0) * double(cells));
            if (now > reported) report->advance(now - reported), reported = now;
        }
    } counted{progress, nCells};
    vtkNew<vtkCallbackCommand> onProgress;
    if (progress) {
        onProgress->SetClientData(&counted);
        onProgress->SetCallback([](vtkObject*, unsigned long, void* self, void* fraction) {
            static_cast<Counted*>(self)->to(*static_cast<double*>(fraction));
        });
        writer->AddObserver(vtkCommand::ProgressEvent, onProgress);
    }
    if (writer->Write() != 1 || writer->GetErrorCode() != 0)
        throw Error(fmt::format("{}: cannot write VTK file", path.string()));
    if (progress) counted.to(1.0);
}

int lagrangeQuadNode(int i, int j, int p) {
    // vtkHigherOrderQuadrilateral::PointIndexFromIJK.
    const bool ib = i == 0 || i == p, jb = j == 0 || j == p;
    if (ib && jb) return i ? (j ? 2 : 1) : (j ? 3 : 0);
    if (jb) return 4 + (i - 1) + (j ? 2 * (p - 1) : 0);
    if (ib) return 4 + (j - 1) + (i ? p - 1 : 3 * (p - 1));
    return 4 + 4 * (p - 1) + (i - 1) + (p - 1) * (j - 1);
}

int lagrangeTriangleNode(int i, int j, int p) {
    HRAD_ASSERT(p <= 3 && i >= 0 && j >= 0 && i + j <= p, "triangle node ({}, {}) of {}", i, j, p);
    if (i == 0 && j == 0) return 0;
    if (i == p) return 1;
    if (j == p) return 2;
    if (j == 0) return 3 + (i - 1);                    // edge 0 -> 1
    if (i + j == p) return 3 + (p - 1) + (j - 1);      // edge 1 -> 2
    if (i == 0) return 3 + 2 * (p - 1) + (p - j - 1);  // edge 2 -> 0
    return 3 + 3 * (p - 1);                            // the interior node of p = 3
}

void writeLagrangeVtu(const std::filesystem::path& path, const LagrangeMesh& m) {
    const std::size_t nCells = m.cellCount();
    if (m.offsets.empty() || m.offsets.back() != m.connectivity.size() || m.quad.size() != nCells)
        throw Error(fmt::format("{}: inconsistent Lagrange cells", path.string()));
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(vtkIdType(m.points.size()));
    for (std::size_t i = 0; i < m.points.size(); ++i)
        points->SetPoint(vtkIdType(i), m.points[i].x, m.points[i].y, m.points[i].z);
    vtkNew<vtkUnstructuredGrid> ug;
    ug->SetPoints(points);
    ug->Allocate(vtkIdType(nCells));
    std::vector<vtkIdType> ids;
    for (std::size_t c = 0; c < nCells; ++c) {
        ids.clear();
        for (std::uint32_t k = m.offsets[c]; k < m.offsets[c + 1]; ++k) {
            if (m.connectivity[k] >= m.points.size())
                throw Error(fmt::format("{}: cell references point {} of {}", path.string(),
                                        m.connectivity[k], m.points.size()));
            ids.push_back(vtkIdType(m.connectivity[k]));
        }
        ug->InsertNextCell(m.quad[c] ? VTK_LAGRANGE_QUADRILATERAL : VTK_LAGRANGE_TRIANGLE,
                           vtkIdType(ids.size()), ids.data());
    }
    for (const DataArray& a : m.cellData)
        ug->GetCellData()->AddArray(toVtk(a, nCells, path.string() + ": cell"));
    for (const DataArray& a : m.pointData)
        ug->GetPointData()->AddArray(toVtk(a, m.points.size(), path.string() + ": point"));
    for (const auto& [name, text] : m.fieldData) {
        vtkNew<vtkStringArray> a;
        a->SetName(name.c_str());
        a->InsertNextValue(text);
        ug->GetFieldData()->AddArray(a);
    }
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetFileName(path.string().c_str());
    writer->SetInputData(ug);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetCompressorTypeToLZ4();  // as writeVtp's

    if (writer->Write() != 1 || writer->GetErrorCode() != 0)
        throw Error(fmt::format("{}: cannot write VTK file", path.string()));
}

LagrangeMesh readLagrangeVtu(const std::filesystem::path& path) {
    if (!std::filesystem::is_regular_file(path))
        throw Error(fmt::format("{}: no such file", path.string()));
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName(path.string().c_str());
    reader->Update();
    vtkUnstructuredGrid* ug = reader->GetOutput();
    if (reader->GetErrorCode() != 0 || ug == nullptr)
        throw Error(fmt::format("{}: cannot read VTK file", path.string()));
    LagrangeMesh out;
    out.points.resize(std::size_t(ug->GetNumberOfPoints()));
    for (vtkIdType i = 0; i < ug->GetNumberOfPoints(); ++i) {
        double p[3];
        ug->GetPoint(i, p);
        out.points[std::size_t(i)] = Vec3(p[0], p[1], p[2]);
    }
    out.degree = 0;
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < ug->GetNumberOfCells(); ++c) {
        const int type = ug->GetCellType(c);
        if (type != VTK_LAGRANGE_QUADRILATERAL && type != VTK_LAGRANGE_TRIANGLE)
            throw Error(fmt::format("{}: cell {} has VTK type {}, not a Lagrange triangle or quad",
                                    path.string(), c, type));
        ug->GetCellPoints(c, ids);
        const int n = int(ids->GetNumberOfIds());
        const bool quad = type == VTK_LAGRANGE_QUADRILATERAL;
        int degree = 0;
        for (int p = 1; p <= 8 && degree == 0; ++p)
            if (n == (quad ? (p + 1) * (p + 1) : (p + 1) * (p + 2) / 2)) degree = p;
        if (degree == 0 || (out.degree != 0 && degree != out.degree))
            throw Error(fmt::format("{}: cell {} has {} nodes, not a Lagrange cell of degree {}",
                                    path.string(), c, n, out.degree));
        out.degree = degree;
        for (vtkIdType k = 0; k < n; ++k) out.connectivity.push_back(std::uint32_t(ids->GetId(k)));
        out.offsets.push_back(std::uint32_t(out.connectivity.size()));
        out.quad.push_back(quad ? 1 : 0);
    }
    for (int i = 0; i < ug->GetCellData()->GetNumberOfArrays(); ++i)
        if (vtkDataArray* a = ug->GetCellData()->GetArray(i)) out.cellData.push_back(fromVtk(a));
    for (int i = 0; i < ug->GetPointData()->GetNumberOfArrays(); ++i)
        if (vtkDataArray* a = ug->GetPointData()->GetArray(i)) out.pointData.push_back(fromVtk(a));
    return out;
}

PolyData readVtp(const std::filesystem::path& path) {
    if (!std::filesystem::is_regular_file(path))
        throw Error(fmt::format("{}: no such file", path.string()));
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(path.string().c_str());
    reader->Update();
    vtkPolyData* pd = reader->GetOutput();
    if (reader->GetErrorCode() != 0 || pd == nullptr)
        throw Error(fmt::format("{}: cannot read VTK file", path.string()));

    PolyData out;
    out.points.resize(std::size_t(pd->GetNumberOfPoints()));
    for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
        double p[3];
        pd->GetPoint(i, p);
        out.points[std::size_t(i)] = Vec3(p[0], p[1], p[2]);
    }
    vtkCellArray* cells = pd->GetNumberOfPolys() > 0 ? pd->GetPolys() : pd->GetLines();
    out.lines = pd->GetNumberOfPolys() == 0 && pd->GetNumberOfLines() > 0;
    if (cells) {
        vtkIdType n = 0;
        const vtkIdType* ids = nullptr;
        for (vtkIdType c = 0; c < cells->GetNumberOfCells(); ++c) {
            cells->GetCellAtId(c, n, ids);
            for (vtkIdType k = 0; k < n; ++k) out.connectivity.push_back(std::uint32_t(ids[k]));
            out.offsets.push_back(std::uint32_t(out.connectivity.size()));
        }
    }
    for (int i = 0; i < pd->GetCellData()->GetNumberOfArrays(); ++i)
        if (vtkDataArray* a = pd->GetCellData()->GetArray(i)) {
            out.cellData.push_back(fromVtk(a));
        } else if (auto* sa =
                       vtkStringArray::SafeDownCast(pd->GetCellData()->GetAbstractArray(i))) {
            std::vector<std::string> v(std::size_t(sa->GetNumberOfValues()));
            for (vtkIdType c = 0; c < sa->GetNumberOfValues(); ++c)
                v[std::size_t(c)] = sa->GetValue(c);
            out.cellStrings.emplace_back(sa->GetName() ? sa->GetName() : "", std::move(v));
        }
    for (int i = 0; i < pd->GetPointData()->GetNumberOfArrays(); ++i)
        if (vtkDataArray* a = pd->GetPointData()->GetArray(i)) out.pointData.push_back(fromVtk(a));
    if (vtkFieldData* fd = pd->GetFieldData())
        for (int i = 0; i < fd->GetNumberOfArrays(); ++i)
            if (auto* a = vtkStringArray::SafeDownCast(fd->GetAbstractArray(i));
                a && a->GetNumberOfValues() > 0 && a->GetName())
                out.fieldData.emplace_back(a->GetName(), a->GetValue(0));
    return out;
}

void writeVtm(const std::filesystem::path& path,
              const std::vector<std::pair<std::string, std::string>>& blocks) {
    std::ostringstream s;
    s << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <vtkMultiBlockDataSet>\n";
    for (std::size_t i = 0; i < blocks.size(); ++i)
        s << "    <DataSet index=\"" << i << "\" name=\"" << xmlEscape(blocks[i].first)
          << "\" file=\"" << xmlEscape(blocks[i].second) << "\"/>\n";
    s << "  </vtkMultiBlockDataSet>\n</VTKFile>\n";
    writeTextFile(path, s.str());
}

void writePvd(const std::filesystem::path& path,
              const std::vector<std::pair<double, std::string>>& steps) {
    std::ostringstream s;
    s.precision(17);
    s << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
    for (const auto& [t, file] : steps)
        s << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\""
          << xmlEscape(file) << "\"/>\n";
    s << "  </Collection>\n</VTKFile>\n";
    writeTextFile(path, s.str());
}

}  // namespace hrad
