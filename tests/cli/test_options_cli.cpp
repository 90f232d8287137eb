// The option declarations (the fields() of
// experiments/methods/include/hrad/methods/method_options.h) as a user meets
// them: range checks on the command line and in scene files, the boolean
// convention, suggestions for misspelt names, the thread cap, stats.json and
// the README's option table.
#include "cli_fixture.h"

#include "../bad_input.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <regex>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using namespace hrad::testing;

namespace {

class Options : public CliFixture {
  protected:
    /// room.toml: the corpus' valid one-quad scene with an [options] table.
    void writeScene(const std::string& options) const {
        std::ofstream(dir / "room.toml")
            << "[[mesh]]\nfile = "
            << nlohmann::json(std::string(HRAD_TEST_DATA) + "/bad/ok_scene.obj").dump()
            << "\n[options]\n"
            << options;
    }
};

// The long names in the first column of a table printed by --help-options-markdown.
std::vector<std::string> tableNames(const std::string& table) {
    std::vector<std::string> names;
    const std::regex row(R"(^\| `--([a-z0-9-]+)`)");
    std::stringstream ss(table);
    std::string line;
    std::smatch m;
    while (std::getline(ss, line))
        if (std::regex_search(line, m, row)) names.push_back(m[1]);
    return names;
}

}  // namespace

TEST_F(Options, NumbersAreRangeCheckedAndTheErrorNamesTheOption) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"solve furnace --tolerance nan", "--tolerance"},
        {"solve furnace --exposure nan", "--exposure"},
        {"solve furnace --bounds-epsilon -1", "--bounds-epsilon"},
        {"solve furnace --f-epsilon inf", "--f-epsilon"},
        {"solve furnace --max-edge -0.5", "--max-edge"},
        {"solve furnace --shadow-rays 1e9", "--shadow-rays"},
        {"solve furnace --threads -2", "--threads"},
        {"compare furnace --dm-mesh-size nan", "--dm-mesh-size"},
        {"reference furnace --points p.csv --out r.csv --min-paths 0", "--min-paths"},
        {"reference furnace --points p.csv --out r.csv --min-paths -5", "--min-paths"},
        {"reference furnace --points p.csv --out r.csv --target-error nan", "--target-error"},
        {"sample-points furnace --out p.csv --per-patch 0", "--per-patch"},
    };
    const std::regex longNumber("[0-9]{20}");
    for (const auto& [args, option] : cases) {
        const Result r =
            run(args +
                (args.rfind("solve", 0) == 0 || args.rfind("compare", 0) == 0 ? " --out out" : ""));
        EXPECT_EQ(r.rc, 2) << args << "\n" << r.err;
        EXPECT_NE(r.err.find(option), std::string::npos) << args << "\n" << r.err;
        EXPECT_FALSE(std::regex_search(r.err, longNumber)) << args << "\n" << r.err;
    }
    // The readable range of a bounded option.
    const Result r = run("solve furnace --quadrature-order 17 --out out");
    EXPECT_NE(r.err.find("--quadrature-order: must be within [1, 16], not 17"), std::string::npos)
        << r.err;
    EXPECT_TRUE(entries().empty());
}

TEST_F(Options, SceneFileOptionErrorsNameFileAndLine) {
    EXPECT_GE(expectCorpusFails("bad_options", {".toml"}), 8u);
}

TEST_F(Options, MisspeltOptionSuggestsTheClosest) {
    Result r = run("solve furnace --bounds-epsilom 1e-3 --out out");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("did you mean --bounds-epsilon?"), std::string::npos) << r.err;
    r = run("reference furnace --points p.csv --out r.csv --min-path 4");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("did you mean --min-paths?"), std::string::npos) << r.err;
    // Nothing close: CLI11's own message.
    r = run("solve furnace --zzzzzzzzzzzz --out out");
    EXPECT_EQ(r.rc, 2);
    EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
    EXPECT_TRUE(entries().empty());
}

TEST_F(Options, ThreadsAreCappedAtFourTimesTheCores) {
    const int most = 4 * std::max(1, int(std::thread::hardware_concurrency()));
    Result r =
        run("solve furnace --method uniform --elements-per-patch 1 --render none "
            "--threads 1000000 --out a");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find("--threads 1000000 capped at " + std::to_string(most)), std::string::npos)
        << r.err;
    auto stats = nlohmann::json::parse(readText(dir / "a" / "stats.json"));
    EXPECT_LE(stats["threads"].get<int>(), most);
    EXPECT_EQ(stats["options"]["threads"]["value"], most);

    writeScene("method = \"uniform\"\nrender = \"none\"\nthreads = 1000000\n");
    r = run("solve room.toml --out b");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find("the scene file's threads = 1000000 capped at"), std::string::npos)
        << r.err;
    stats = nlohmann::json::parse(readText(dir / "b" / "stats.json"));
    EXPECT_LE(stats["threads"].get<int>(), most);
    EXPECT_EQ(stats["options"]["threads"]["source"], "scene file");
}

TEST_F(Options, EveryBooleanIsNameOrNoName) {
    // --NAME alone, --NAME=false, --no-NAME, and the older --no-NAME flags.
    Result r =
        run("solve furnace --method hierarchical --no-final-gather --solve-bounds "
            "--linear-push=false --no-shaft-culling --max-passes 2 --render none -q "
            "--out a");
    ASSERT_EQ(r.rc, 0) << r.err;
    auto stats = nlohmann::json::parse(readText(dir / "a" / "stats.json"));
    EXPECT_EQ(stats["parameters"]["final_gather"], false);
    EXPECT_EQ(stats["parameters"]["solve_bounds"], true);
    EXPECT_EQ(stats["parameters"]["linear_push"], false);
    EXPECT_EQ(stats["parameters"]["shaft_culling"], false);
    EXPECT_EQ(stats["options"]["final-gather"]["value"], false);
    EXPECT_EQ(stats["options"]["final-gather"]["source"], "command line");
    EXPECT_EQ(stats["options"]["shaft-culling"]["value"], false);
    EXPECT_FALSE(stats["options"].contains("no-final-gather"));
    // A word that is not a boolean is a usage error naming the option.
    r = run("solve furnace --final-gather maybe --out b");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--final-gather"), std::string::npos) << r.err;
}

TEST_F(Options, StatsRecordEveryDeclaredOptionWithItsValue) {
    const Result table = run("solve --help-options-markdown");
    ASSERT_EQ(table.rc, 0) << table.err;
    const std::vector<std::string> names = tableNames(table.out);
    ASSERT_GE(names.size(), 40u) << table.out;
    const Result r =
        run("solve furnace --method uniform --elements-per-patch 1 --render none "
            "--bounds-epsilon 3e-4 -q --out a");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto stats = nlohmann::json::parse(readText(dir / "a" / "stats.json"));
    for (const std::string& n : names) {
        ASSERT_TRUE(stats["options"].contains(n)) << n;
        EXPECT_FALSE(stats["options"][n]["value"].is_null()) << n;
    }
    EXPECT_EQ(stats["options"]["bounds-epsilon"]["value"], 3e-4);
    EXPECT_EQ(stats["options"]["ambient"]["value"], true);
    EXPECT_EQ(stats["options"]["max-links"]["value"], 100000000);
    // Flags not given are false; given, true.
    EXPECT_EQ(stats["options"]["pfm"]["value"], false);
    EXPECT_EQ(stats["options"]["no-cache"]["value"], false);
    EXPECT_EQ(stats["options"]["quiet"]["value"], true);
    // The library's parameters: its declared fields under their option names.
    EXPECT_EQ(stats["parameters"]["mesh"]["elements_per_patch"], 1);
    EXPECT_EQ(stats["parameters"]["form_factors"]["form_factor"], "quadrature");
    EXPECT_EQ(stats["parameters"]["solver"]["direct_limit"], 6000);
}

TEST_F(Options, ReadmeTableIsTheDeclarations) {
    const Result table = run("solve --help-options-markdown");
    ASSERT_EQ(table.rc, 0) << table.err;
    const std::string readme = readText(fs::path(HRAD_SCENES) / ".." / ".." / "README.md");
    EXPECT_NE(readme.find(table.out), std::string::npos)
        << "README.md's option table differs from `hrad solve --help-options-markdown`; paste "
           "its output into the README:\n"
        << table.out;
}
