#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/evaluation/csv.h>
#include <hrad/evaluation/reference_points.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace hrad;
using namespace hrad::evaluation;
namespace fs = std::filesystem;

namespace {

class CsvFile : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() /
              ("hrad-csv-" + std::to_string(getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string write(const std::string& name, const std::string& text) {
        std::ofstream(dir / name) << text;
        return (dir / name).string();
    }
    /// The message of the InputError that `f` throws; "" if it throws none.
    template <class F>
    static std::string inputError(F f) {
        try {
            f();
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    }
    fs::path dir;
};

// One point on the furnace's floor (z = 0, normal +z), value 2.
const char* kFloorPoint = "0.5,0.5,0,0,0,1";

}  // namespace

TEST_F(CsvFile, ReadsHeaderRowsAndLines) {
    const std::string f = write("a.csv", "# comment\nx, y ,z\n\n1,2,3\n4,5,6\n");
    const Csv csv = readCsv(f);
    ASSERT_EQ(csv.header.size(), 3u);
    EXPECT_EQ(csv.header[1], "y");
    EXPECT_EQ(csv.headerLine, 2);
    ASSERT_EQ(csv.rows.size(), 2u);
    EXPECT_EQ(csv.lines[1], 5);
    EXPECT_EQ(csv.column("z", f), 2);
    EXPECT_NE(inputError([&] { csv.column("w", f); }).find("a.csv:2: the header has no column 'w'"),
              std::string::npos);
}

TEST_F(CsvFile, RepeatedColumnNameIsAnError) {
    // Two B_r columns: either value would be read silently.
    const std::string f = write(
        "dup.csv", "x,y,z,nx,ny,nz,B_r,B_g,B_b,B_r\n" + std::string(kFloorPoint) + ",1,1,1,2\n");
    const std::string msg = inputError([&] { readCsv(f); });
    EXPECT_NE(msg.find("dup.csv:1: column 'B_r' appears twice"), std::string::npos) << msg;
}

TEST_F(CsvFile, ReferenceWithHeaderAndNoRowsIsAnError) {
    const std::string f = write("empty.csv", "x,y,z,nx,ny,nz,B_r,B_g,B_b\n");
    EXPECT_TRUE(readCsv(f).rows.empty());  // a valid table
    const Scene scene = furnaceScene();
    const std::string msg = inputError([&] { referenceFromCsv(scene, f); });
    EXPECT_NE(msg.find("empty.csv:1: a header and no rows"), std::string::npos) << msg;

    const std::string one =
        write("one.csv", "x,y,z,nx,ny,nz,B_r,B_g,B_b\n" + std::string(kFloorPoint) + ",2,2,2\n");
    const ReferenceInput in = referenceFromCsv(scene, one);
    ASSERT_EQ(in.values.size(), 1u);
    EXPECT_EQ(in.values[0], Color(2.0));
    EXPECT_GE(in.points[0].patch, 0);
}

TEST_F(CsvFile, FolderAndBinaryDataAreNamed) {
    fs::create_directories(dir / "points");
    std::string msg = inputError([&] { readCsv((dir / "points").string()); });
    EXPECT_NE(msg.find("is a directory"), std::string::npos) << msg;
    const std::string bin = write("bin.csv", std::string("x,y\n1,\0", 7) + "2\n");
    msg = inputError([&] { readCsv(bin); });
    EXPECT_NE(msg.find("bin.csv"), std::string::npos) << msg;
    EXPECT_NE(msg.find("binary data"), std::string::npos) << msg;
    msg = inputError([&] { readCsv((dir / "missing.csv").string()); });
    EXPECT_NE(msg.find("missing.csv"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
}

TEST_F(CsvFile, NumbersMustBeFinite) {
    EXPECT_EQ(csvNumber("2.5", "f", 3, "x"), 2.5);
    for (const char* bad : {"nan", "inf", "1e999", "2,5", "", "x"}) {
        const std::string msg = inputError([&] { csvNumber(bad, "f", 3, "x"); });
        EXPECT_NE(msg.find("f:3: column 'x'"), std::string::npos) << bad << ": " << msg;
    }
}
