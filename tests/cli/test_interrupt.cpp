// An interrupted run (SIGINT, SIGTERM) exits with 128 + the signal number and
// leaves the previous complete output folder as it was, with no staging
// folder beside it.
#include "cli_process.h"

#include <map>

namespace hrad::testing {
namespace {

std::map<std::string, std::string> folderContents(const fs::path& dir) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = readBytes(e.path());
    return files;
}

std::vector<std::string> entries(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().rfind(".std", 0) != 0)  // the captured output
            names.push_back(e.path().filename());
    return names;
}

void interruptLongRun(int sig) {
    const fs::path dir = scratchFolder("hrad-test-interrupt");
    // The previous complete output of a quick run into the same folder.
    std::string err;
    ASSERT_EQ(runHrad(dir,
                      {"solve", "furnace", "--method", "uniform", "--out", "out", "-q",
                       "--resolution", "8", "--spp", "1"},
                      &err),
              0)
        << err;
    const auto before = folderContents(dir / "out");
    ASSERT_TRUE(before.count("mesh.vtp") && before.count("stats.json"));

    // A fine uniform solve that takes minutes: about 13,000 elements.
    HradProcess p(dir, {"solve", "cornell", "--method", "uniform", "--max-edge-relative", "0.02",
                        "--out", "out", "-q"});
    const fs::path staging = dir / (".out.tmp-" + std::to_string(p.pid()));
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!fs::exists(staging) && p.running() && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(fs::exists(staging)) << "no staging folder appeared\n" << p.err();
    // Into the solve, past the opening of the output folder.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ASSERT_TRUE(p.running()) << p.err();
    p.signal(sig);
    ASSERT_TRUE(p.wait(std::chrono::seconds(60))) << "no exit after the signal";

    ASSERT_TRUE(WIFEXITED(p.status())) << p.err();
    EXPECT_EQ(WEXITSTATUS(p.status()), 128 + sig) << p.err();
    EXPECT_NE(p.err().find("interrupted"), std::string::npos) << p.err();
    EXPECT_EQ(entries(dir), std::vector<std::string>{"out"}) << "staging folder left behind";
    EXPECT_TRUE(folderContents(dir / "out") == before) << "previous output changed";
    fs::remove_all(dir);
}

TEST(Interrupt, SigintKeepsThePreviousOutput) {
    interruptLongRun(SIGINT);
}

TEST(Interrupt, SigtermKeepsThePreviousOutput) {
    interruptLongRun(SIGTERM);
}

TEST(Interrupt, SigintBeforeAnyOutputLeavesNothing) {
    const fs::path dir = scratchFolder("hrad-test-interrupt");
    HradProcess p(dir, {"solve", "cornell", "--method", "uniform", "--max-edge-relative", "0.02",
                        "--out", "fresh", "-q"});
    const fs::path staging = dir / (".fresh.tmp-" + std::to_string(p.pid()));
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!fs::exists(staging) && p.running() && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(fs::exists(staging)) << p.err();
    p.signal(SIGINT);
    ASSERT_TRUE(p.wait(std::chrono::seconds(60)));
    ASSERT_TRUE(WIFEXITED(p.status())) << p.err();
    EXPECT_EQ(WEXITSTATUS(p.status()), 130);
    EXPECT_TRUE(entries(dir).empty()) << "output or staging folder left behind";
    fs::remove_all(dir);
}

}  // namespace
}  // namespace hrad::testing
