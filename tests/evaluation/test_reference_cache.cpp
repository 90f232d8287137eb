#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/visibility.h>
#include <hrad/core/vtk_io.h>
#include <hrad/evaluation/reference_cache.h>
#include <hrad/solvers/uniform_method.h>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace hrad;
using namespace hrad::evaluation;
using namespace hrad::solvers;
namespace fs = std::filesystem;

namespace {

class ReferenceCache : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() /
              ("hrad-cache-" + std::to_string(getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        cache.dir = dir.string();
    }
    void TearDown() override { fs::remove_all(dir); }

    /// cachedSolve of the furnace by a coarse uniform mesh, counting solves.
    ReferenceSolution get(const nlohmann::json& parameters = {{"elements-per-patch", "4"}}) {
        return cachedSolve(scene, {"uniform", parameters, "uniform:4"}, cache, [&] {
            ++solves;
            UniformMethodOptions o;
            o.mesh.elementsPerPatch = 4;
            return solveUniform(scene, vis, o);
        });
    }
    fs::path note(const ReferenceSolution& r) const {
        fs::path n = r.file;
        return n.replace_extension(".json");
    }
    static void expectSame(const MeshSolution& a, const MeshSolution& b) {
        EXPECT_EQ(a.vertices, b.vertices);
        EXPECT_EQ(a.corners, b.corners);
        EXPECT_EQ(a.cornerOffset, b.cornerOffset);
        EXPECT_EQ(a.patch, b.patch);
        EXPECT_EQ(a.radiosity, b.radiosity);
        EXPECT_EQ(a.vertexRadiosity, b.vertexRadiosity);
    }

    Scene scene = furnaceScene();
    Visibility vis{scene};
    CacheOptions cache;
    fs::path dir;
    int solves = 0;
};

std::string readText(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

}  // namespace

TEST_F(ReferenceCache, StoresAVtpAndLoadsItBitForBit) {
    const ReferenceSolution a = get();
    EXPECT_EQ(solves, 1);
    EXPECT_FALSE(a.fromCache);
    ASSERT_EQ(a.file.extension(), ".vtp");
    ASSERT_TRUE(fs::is_regular_file(a.file));
    ASSERT_TRUE(fs::is_regular_file(note(a)));
    // What ParaView opens: the solution's arrays, as in mesh.vtp.
    const PolyData pd = readVtp(a.file);
    EXPECT_EQ(pd.cellCount(), a.solution.size());
    const auto j = nlohmann::json::parse(readText(note(a)));
    EXPECT_EQ(j["key"], a.key);
    EXPECT_EQ(j["vtp_sha256"].get<std::string>().size(), 64u);

    const ReferenceSolution b = get();
    EXPECT_EQ(solves, 1);
    EXPECT_TRUE(b.fromCache);
    EXPECT_EQ(b.key, a.key);
    expectSame(a.solution, b.solution);
    EXPECT_EQ(b.solution.method, a.solution.method);
}

TEST_F(ReferenceCache, KeyFollowsParametersAndSceneContent) {
    const ReferenceSolution a = get();
    const ReferenceSolution b = get({{"elements-per-patch", "4"}, {"shadow-rays", "4"}});
    EXPECT_EQ(solves, 2);
    EXPECT_NE(a.key, b.key);
    EXPECT_NE(a.file, b.file);
    EXPECT_EQ(sceneDigest(furnaceScene()), sceneDigest(scene));
    EXPECT_NE(sceneDigest(furnaceScene(1.0, Color(0.6))), sceneDigest(scene));
    EXPECT_NE(sceneDigest(furnaceScene(2.0)), sceneDigest(scene));
}

TEST_F(ReferenceCache, NanValuesWithAValidChecksumAreSolvedAgain) {
    const ReferenceSolution a = get();
    // Overwrite the radiosity with NaN and make the note's checksum agree, so
    // that only the finiteness check can catch it.
    PolyData pd = readVtp(a.file);
    for (DataArray& arr : pd.cellData)
        if (arr.name == "radiosity") std::fill(arr.values.begin(), arr.values.end(), std::nan(""));
    writeVtp(a.file, pd);
    const fs::path sumFile = dir / "sum";
    ASSERT_EQ(
        std::system(("sha256sum '" + a.file.string() + "' > '" + sumFile.string() + "'").c_str()),
        0);
    auto j = nlohmann::json::parse(readText(note(a)));
    j["vtp_sha256"] = readText(sumFile).substr(0, 64);
    std::ofstream(note(a)) << j.dump(2);

    const ReferenceSolution b = get();
    EXPECT_EQ(solves, 2);
    EXPECT_FALSE(b.fromCache);
    expectSame(a.solution, b.solution);
    for (const Color& c : b.solution.radiosity) EXPECT_TRUE(std::isfinite(c.x));
    EXPECT_TRUE(get().fromCache);  // the entry was replaced
    EXPECT_EQ(solves, 2);
}

TEST_F(ReferenceCache, ChangedOrMissingPartsAreSolvedAgain) {
    const ReferenceSolution a = get();
    // A changed byte of the .vtp: the checksum no longer holds.
    std::string bytes = readText(a.file);
    bytes[bytes.size() / 2] ^= 0x20;
    std::ofstream(a.file, std::ios::binary) << bytes;
    EXPECT_FALSE(get().fromCache);
    EXPECT_EQ(solves, 2);
    // A missing note.
    fs::remove(note(a));
    EXPECT_FALSE(get().fromCache);
    EXPECT_EQ(solves, 3);
    // A note of another key.
    auto j = nlohmann::json::parse(readText(note(a)));
    j["key"] = std::string(64, '0');
    std::ofstream(note(a)) << j.dump(2);
    EXPECT_FALSE(get().fromCache);
    EXPECT_EQ(solves, 4);
    EXPECT_TRUE(get().fromCache);
}

TEST_F(ReferenceCache, NoCacheNeitherReadsNorWrites) {
    cache.noCache = true;
    const ReferenceSolution a = get();
    EXPECT_TRUE(a.file.empty());
    EXPECT_FALSE(fs::exists(dir));
    EXPECT_FALSE(get().fromCache);
    EXPECT_EQ(solves, 2);
}

TEST_F(ReferenceCache, EntryRoundTripChecksItsArrays) {
    UniformMethodOptions o;
    o.mesh.elementsPerPatch = 4;
    MeshSolution sol = solveUniform(scene, vis, o);
    sol.reconstructVertexRadiosity();
    PolyData pd = cacheEntry(scene, sol);
    expectSame(readCacheEntry(pd, scene, "e.vtp"), sol);

    PolyData bad = pd;
    bad.connectivity[0] = std::uint32_t(bad.points.size());
    EXPECT_THROW(readCacheEntry(bad, scene, "e.vtp"), Error);
    bad = pd;
    bad.pointData[0].values[1] = std::nan("");
    EXPECT_THROW(readCacheEntry(bad, scene, "e.vtp"), Error);
    bad = pd;
    bad.cellData.erase(bad.cellData.begin());  // radiosity
    EXPECT_THROW(readCacheEntry(bad, scene, "e.vtp"), Error);
    bad = pd;
    for (DataArray& a : bad.cellData)
        if (a.name == "patch_id") a.values[0] = double(scene.patches.size());
    EXPECT_THROW(readCacheEntry(bad, scene, "e.vtp"), Error);
}
