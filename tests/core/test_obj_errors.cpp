// Every malformed input in tests/data/bad stops the loader with an InputError
// that names the file, the line where there is one, and the problem.
#include <hrad/core/error.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/scene_file.h>

#include <gtest/gtest.h>

#include "../bad_input.h"

#include <filesystem>
#include <fstream>

using namespace hrad;
namespace fs = std::filesystem;

namespace {

using hrad::testing::expectedMessage;

std::vector<fs::path> corpus() {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(std::string(HRAD_TEST_DATA) + "/bad")) {
        const auto ext = e.path().extension();
        if ((ext == ".obj" || ext == ".toml") && e.path().filename() != "ok_scene.obj")
            files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace

TEST(BadInput, CorpusIsLargeEnough) {
    EXPECT_GE(corpus().size(), 30u);
}

TEST(BadInput, EveryFileFailsWithItsMessage) {
    for (const fs::path& p : corpus()) {
        const std::string want = expectedMessage(p);
        ASSERT_FALSE(want.empty()) << p << " has no '# expect:' line";
        try {
            loadSceneSource(p.string());
            ADD_FAILURE() << p << " was accepted";
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(want), std::string::npos) << p << ": " << msg;
            // The message names a file of the corpus.
            EXPECT_NE(msg.find("bad/"), std::string::npos) << msg;
        } catch (const std::exception& e) {
            ADD_FAILURE() << p << " threw a non-input error: " << e.what();
        }
    }
}

TEST(BadInput, LineNumbersPointAtTheFace) {
    try {
        loadSceneSource(std::string(HRAD_TEST_DATA) + "/bad/obj_index_out_of_range.obj");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.line(), 8);
        EXPECT_NE(std::string(e.what()).find("obj_index_out_of_range.obj:8:"), std::string::npos);
    }
}

TEST(BadInput, MissingFileAndUnknownScene) {
    EXPECT_THROW(loadSceneSource("/nonexistent/scene.obj"), InputError);
    EXPECT_THROW(loadSceneSource("no-such-builtin"), InputError);
}

TEST(BadInput, MillionDegenerateFacesStopAtTheFirst) {
    std::string text = "v 0 0 0\nv 1 0 0\nv 2 0 0\n";
    text.reserve(text.size() + 1000000 * 8);
    for (int i = 0; i < 1000000; ++i) text += "f 1 2 3\n";
    Scene s;
    parseMtl("newmtl w\nKd 0.5 0.5 0.5\n", "m.mtl", s);
    try {
        parseObj(text, "million.obj", {}, s);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.line(), 4);
    }
}
