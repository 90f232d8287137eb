// `hrad info` reports coincident duplicates (removed), coplanar overlaps and
// T-junctions of the input.
#include <nlohmann/json.hpp>

#include "cli_process.h"

namespace hrad::testing {
namespace {

TEST(GeometryWarnings, InfoReportsDuplicatesOverlapsAndTJunctions) {
    const fs::path dir = scratchFolder("hrad-test-geometry");
    std::ofstream(dir / "d.obj") << "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\n"
                                    "v 3 0 0\nv 3 0.5 0\nv 2 0.5 0\nv 3 1 0\n"
                                    "v 0.5 0.25 0\nv 1.5 0.25 0\nv 1.5 0.75 0\nv 0.5 0.75 0\n"
                                    "f 1 2 3 4\nf 2 5 6 7\nf 7 6 8 3\nf 1 2 3 4\nf 9 10 11 12\n";
    std::ofstream(dir / "clean.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    std::string err;
    ASSERT_EQ(runHrad(dir, {"info", "d.obj", "--json", "-q"}, &err), 0) << err;
    auto j = nlohmann::json::parse(readBytes(dir / ".stdout"));
    std::string all;
    for (const auto& w : j["warnings"]) all += w.get<std::string>() + "\n";
    // The second copy of the first face (line 16) is removed...
    EXPECT_NE(all.find("1 polygon(s) coincide with an earlier polygon facing the same way"),
              std::string::npos)
        << all;
    EXPECT_NE(all.find("d.obj:13 and d.obj:16"), std::string::npos) << all;
    // ...the square inside it overlaps it and is cut out of it (four pieces
    // around the square)...
    EXPECT_NE(all.find("1 pair(s) of coplanar polygons"), std::string::npos) << all;
    EXPECT_NE(all.find("d.obj:13 cut by "), std::string::npos) << all;
    EXPECT_NE(all.find("d.obj:17"), std::string::npos) << all;
    EXPECT_NE(all.find("1 polygon(s) cut into 4 convex piece(s)"), std::string::npos) << all;
    EXPECT_EQ(j["patches"].get<int>(), 7) << j.dump();
    // ...and (2, 0.5) lies on an edge of a piece, once now that the face is
    // there once; the square's four corners lie on the pieces' edges, and
    // a piece's corner (2, 0.25) on the edge of the face at line 14.
    EXPECT_NE(all.find("6 T-junction(s)"), std::string::npos) << all;

    ASSERT_EQ(runHrad(dir, {"info", "clean.obj", "-q"}, &err), 0) << err;
    const std::string text = readBytes(dir / ".stdout");
    EXPECT_EQ(text.find("T-junction"), std::string::npos) << text;
    EXPECT_EQ(text.find("overlap"), std::string::npos) << text;
    fs::remove_all(dir);
}

}  // namespace
}  // namespace hrad::testing
