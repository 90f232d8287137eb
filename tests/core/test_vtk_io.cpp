// VTK XML output: mesh.vtp read back through VTK's reader; .vtm and .pvd text.
#include <hrad/core/error.h>
#include <hrad/core/solution.h>
#include <hrad/core/vtk_io.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <fstream>
#include <sstream>

namespace hrad {
namespace {

namespace fs = std::filesystem;

struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& tag) {
        path =
            fs::temp_directory_path() / ("hrad-test-vtk-" + tag + "-" + std::to_string(getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
};

const DataArray* find(const std::vector<DataArray>& arrays, const std::string& name) {
    for (const DataArray& a : arrays)
        if (a.name == name) return &a;
    return nullptr;
}

std::string readText(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
        ++n;
    return n;
}

TEST(VtkIo, MeshVtpHasDocumentedArrays) {
    Scene scene;
    scene.materials.push_back(Material{"white", Color(0.7, 0.6, 0.5), Color(0.0), false});
    scene.materials.push_back(Material{"light", Color(0.0), Color(2.0), false});
    scene.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);
    scene.addPatch({{0, 0, 1}, {0, 1, 1}, {1, 0, 1}}, 1);

    MeshSolution sol;
    sol.method = "test";
    sol.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 1, 1}, {1, 0, 1}};
    const std::array<std::uint32_t, 3> a{0, 1, 2}, b{0, 2, 3}, c{4, 5, 6};
    sol.addElement(a, 0, 1, Color(1, 2, 3));
    sol.addElement(b, 0, 1, Color(4, 5, 6));
    sol.addElement(c, 1, 0, Color(7, 8, 9));
    sol.reconstructVertexRadiosity();
    sol.extraCellData.push_back(DataArray::scalar("links_gathered", {3, 4, 5}));

    TempDir dir("mesh");
    const fs::path file = dir.path / "mesh.vtp";
    writeVtp(file, toPolyData(scene, sol));
    const PolyData pd = readVtp(file);

    EXPECT_FALSE(pd.lines);
    ASSERT_EQ(pd.points.size(), 7u);
    ASSERT_EQ(pd.cellCount(), 3u);
    EXPECT_EQ(pd.connectivity, sol.corners);
    EXPECT_EQ(pd.points[6], Vec3(1, 0, 1));

    const std::vector<std::pair<std::string, int>> expected = {
        {"radiosity", 3}, {"emission", 3}, {"reflectance", 3},   {"patch_id", 1},
        {"level", 1},     {"area", 1},     {"links_gathered", 1}};
    for (const auto& [name, comps] : expected) {
        const DataArray* arr = find(pd.cellData, name);
        ASSERT_NE(arr, nullptr) << name;
        EXPECT_EQ(arr->components, comps) << name;
        EXPECT_EQ(arr->values.size(), 3u * comps) << name;
    }
    EXPECT_EQ(find(pd.cellData, "radiosity")->values[5], 6.0);
    EXPECT_NEAR(find(pd.cellData, "emission")->values[6], 2.0 * kPi, 1e-12);
    EXPECT_EQ(find(pd.cellData, "reflectance")->values[1], 0.6);
    EXPECT_EQ(find(pd.cellData, "patch_id")->values, (std::vector<double>{0, 0, 1}));
    EXPECT_EQ(find(pd.cellData, "level")->values, (std::vector<double>{1, 1, 0}));
    EXPECT_NEAR(find(pd.cellData, "area")->values[0], 0.5, 1e-12);
    EXPECT_EQ(find(pd.cellData, "links_gathered")->values[2], 5.0);

    const DataArray* pr = find(pd.pointData, "radiosity");
    ASSERT_NE(pr, nullptr);
    EXPECT_EQ(pr->components, 3);
    EXPECT_EQ(pr->values.size(), 21u);
    // Vertex 0 is shared by the two equal-area elements of patch 0.
    EXPECT_NEAR(pr->values[0], 2.5, 1e-12);
    // Luminance beside radiosity, in cells and at vertices.
    const DataArray* cl = find(pd.cellData, "luminance");
    ASSERT_NE(cl, nullptr);
    EXPECT_NEAR(cl->values[2], luminance(Color(7, 8, 9)), 1e-12);
    const DataArray* pl = find(pd.pointData, "luminance");
    ASSERT_NE(pl, nullptr);
    EXPECT_NEAR(pl->values[0], luminance(Color(2.5, 3.5, 4.5)), 1e-12);
}

TEST(VtkIo, FieldDataStringsRoundTrip) {
    PolyData pd;
    pd.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    pd.addCell({0, 1, 2});
    pd.fieldData = {{"method", "hierarchical"}, {"options", R"({"spp": 4})"}};
    TempDir dir("field");
    writeVtp(dir.path / "f.vtp", pd);
    EXPECT_EQ(readVtp(dir.path / "f.vtp").fieldData, pd.fieldData);
}

TEST(VtkIo, PolylinesRoundTrip) {
    PolyData pd;
    pd.lines = true;
    pd.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    pd.addCell({0, 1});
    pd.addCell({1, 2});
    pd.cellData.push_back(DataArray::scalar("order", {0, 2}));
    pd.pointData.push_back(DataArray::vectors("n", {{0, 0, 1}, {0, 0, 1}, {0, 1, 0}}));
    TempDir dir("lines");
    writeVtp(dir.path / "lines.vtp", pd);
    const PolyData back = readVtp(dir.path / "lines.vtp");
    EXPECT_TRUE(back.lines);
    EXPECT_EQ(back.cellCount(), 2u);
    EXPECT_EQ(back.connectivity, pd.connectivity);
    ASSERT_EQ(back.cellData.size(), 1u);
    EXPECT_EQ(back.cellData[0].values, (std::vector<double>{0, 2}));
    ASSERT_EQ(back.pointData.size(), 1u);
    EXPECT_EQ(back.pointData[0].values[7], 1.0);
}

TEST(VtkIo, RejectsMismatchedArrays) {
    PolyData pd;
    pd.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    pd.addCell({0, 1, 2});
    pd.cellData.push_back(DataArray::scalar("bad", {1, 2}));
    TempDir dir("bad");
    EXPECT_THROW(writeVtp(dir.path / "bad.vtp", pd), Error);
    EXPECT_THROW(readVtp(dir.path / "missing.vtp"), Error);
}

TEST(VtkIo, VtmAndPvdAreWellFormed) {
    TempDir dir("collections");
    writeVtm(dir.path / "compare.vtm", {{"reference", "reference.vtp"}, {"a&b", "method.vtp"}});
    const std::string vtm = readText(dir.path / "compare.vtm");
    EXPECT_EQ(vtm.rfind("<?xml", 0), 0u);
    EXPECT_NE(vtm.find("type=\"vtkMultiBlockDataSet\""), std::string::npos);
    EXPECT_EQ(count(vtm, "<DataSet "), 2);
    EXPECT_NE(vtm.find("index=\"1\" name=\"a&amp;b\" file=\"method.vtp\""), std::string::npos);
    EXPECT_EQ(count(vtm, "<vtkMultiBlockDataSet>"), 1);
    EXPECT_EQ(count(vtm, "</vtkMultiBlockDataSet>"), 1);
    EXPECT_EQ(count(vtm, "</VTKFile>"), 1);

    writePvd(dir.path / "series.pvd", {{0, "steps/step_0000.vtp"}, {10, "steps/step_0010.vtp"}});
    const std::string pvd = readText(dir.path / "series.pvd");
    EXPECT_NE(pvd.find("type=\"Collection\""), std::string::npos);
    EXPECT_EQ(count(pvd, "<DataSet "), 2);
    EXPECT_NE(pvd.find("timestep=\"10\""), std::string::npos);
    EXPECT_NE(pvd.find("file=\"steps/step_0010.vtp\""), std::string::npos);
    EXPECT_EQ(count(pvd, "<Collection>"), 1);
    EXPECT_EQ(count(pvd, "</Collection>"), 1);
    // No temporary files left beside them.
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir.path)) files += e.is_regular_file();
    EXPECT_EQ(files, 2);
}

}  // namespace
}  // namespace hrad
