// Reference inputs of `hrad solve` and `hrad reference` that must be refused
// or read as the user meant: repeated CSV columns, a CSV without rows, a
// folder as points file, scene-file paths, and a cache entry damaged into NaN.
#include <gtest/gtest.h>

#include "cli_fixture.h"

#include <hrad/core/vtk_io.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace fs = std::filesystem;
using hrad::testing::readText;

namespace {

class ReferenceInputs : public hrad::testing::CliFixture {
  protected:
    /// A reference CSV for the furnace (B = 2) at 1 point per patch, with
    /// `extraHeader` and `extraCell` appended to every line.
    void writeFurnaceReference(const std::string& name, const std::string& extraHeader = "",
                               const std::string& extraCell = "", bool rows = true) {
        ASSERT_EQ(run("sample-points furnace --per-patch 1 --out pts.csv").rc, 0);
        std::ifstream in(dir / "pts.csv");
        std::ofstream out(dir / name);
        std::string line;
        std::getline(in, line);
        out << line << ",B_r,B_g,B_b" << extraHeader << "\n";
        while (rows && std::getline(in, line)) out << line << ",2,2,2" << extraCell << "\n";
    }
    static const std::string kSolve;
};

const std::string ReferenceInputs::kSolve =
    "solve furnace --method uniform --elements-per-patch 4 --render none --out o ";

}  // namespace

TEST_F(ReferenceInputs, RepeatedColumnIsRefused) {
    writeFurnaceReference("dup.csv", ",B_r", ",7");
    const Result r = run(kSolve + "--reference dup.csv");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("dup.csv:1: column 'B_r' appears twice"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST_F(ReferenceInputs, HeaderWithoutRowsIsAnError) {
    writeFurnaceReference("empty.csv", "", "", false);
    Result r = run(kSolve + "--reference empty.csv");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("empty.csv:1: a header and no rows"), std::string::npos) << r.err;
    std::ofstream(dir / "nopts.csv") << "x,y,z,nx,ny,nz\n";
    r = run("reference furnace --points nopts.csv --out ref.csv");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("nopts.csv:1: a header and no rows"), std::string::npos) << r.err;
}

TEST_F(ReferenceInputs, PointsFolderIsNamedAsAFolder) {
    fs::create_directories(dir / "ptsdir");
    const Result r = run("reference furnace --points ptsdir --out ref.csv");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("ptsdir: points file is a directory"), std::string::npos) << r.err;
}

TEST_F(ReferenceInputs, SceneFileReferenceIsRelativeToTheSceneFile) {
    fs::create_directories(dir / "scene");
    {
        std::ofstream(dir / "scene" / "box.mtl") << "newmtl floor\nKd 0.5 0.5 0.5\n"
                                                    "newmtl light\nKd 0 0 0\nKe 5 5 5\n";
        std::ofstream(dir / "scene" / "box.obj")
            << "mtllib box.mtl\nv 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\n"
               "v 4 4 5\nv 6 4 5\nv 6 6 5\nv 4 6 5\n"
               "usemtl floor\nf 1 2 3 4\nusemtl light\nf 5 8 7 6\n";
        std::ofstream(dir / "scene" / "ref.csv") << "x,y,z,nx,ny,nz,B_r,B_g,B_b\n"
                                                    "5,5,0,0,0,1,1,1,1\n";
        std::ofstream(dir / "scene" / "scene.toml") << "[[mesh]]\nfile = \"box.obj\"\n"
                                                       "[options]\nreference = \"ref.csv\"\n";
    }
    // Run from the folder above: ref.csv is beside the scene file, not here.
    const Result r = run("solve scene/scene.toml --method uniform --render none --out o");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto stats = nlohmann::json::parse(readText(dir / "o" / "stats.json"));
    EXPECT_EQ(stats["reference_error"]["file"], "scene/ref.csv");
    EXPECT_EQ(stats["reference_error"]["cell"]["points"], 1);
}

TEST_F(ReferenceInputs, CacheEntryOfNaNIsSolvedAgain) {
    const std::string solve = kSolve + "--reference uniform:3 --cache-dir cache";
    Result r = run(solve);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto e1 = nlohmann::json::parse(readText(dir / "o" / "stats.json"))["reference_error"];
    ASSERT_TRUE(e1["vertex"]["luminance"]["l2"].is_number());
    const double l2 = e1["vertex"]["luminance"]["l2"].get<double>();

    // The values overwritten with NaN, the note's checksum made to agree.
    const fs::path vtp = e1["method_reference"]["cache_file"].get<std::string>();
    hrad::PolyData pd = hrad::readVtp(vtp);
    for (auto* data : {&pd.cellData, &pd.pointData})
        for (hrad::DataArray& a : *data)
            if (a.name == "radiosity") std::fill(a.values.begin(), a.values.end(), std::nan(""));
    hrad::writeVtp(vtp, pd);
    fs::path note = vtp;
    note.replace_extension(".json");
    ASSERT_EQ(std::system(("sha256sum " + hrad::testing::quote(vtp.string()) + " > " +
                           hrad::testing::quote((dir / "sum").string()))
                              .c_str()),
              0);
    auto j = nlohmann::json::parse(readText(note));
    j["vtp_sha256"] = readText(dir / "sum").substr(0, 64);
    std::ofstream(note) << j.dump(2);

    r = run(solve);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
    const auto e2 = nlohmann::json::parse(readText(dir / "o" / "stats.json"))["reference_error"];
    EXPECT_EQ(e2["method_reference"]["from_cache"], false);
    // The error against the re-solved reference, not against NaN.
    ASSERT_TRUE(e2["vertex"]["luminance"]["l2"].is_number()) << e2.dump();
    EXPECT_EQ(e2["vertex"]["luminance"]["l2"].get<double>(), l2);
}
