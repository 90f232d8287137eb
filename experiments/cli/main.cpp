// The `hrad` command line: solve, compare, reference, sample-points, info,
// image-error.
//
// Exit codes: 0 success, 1 a runtime or input error (the message names the
// file and line where there is one), 2 a usage error.
#include "commands.h"

#include <hrad/core/error.h>

#include <cstdio>
#include <new>

#ifndef HRAD_VERSION
#define HRAD_VERSION "unknown"
#endif

namespace hrad::cli {

namespace {
std::vector<std::string>& args() {
    static std::vector<std::string> a;
    return a;
}
}  // namespace

const std::vector<std::string>& commandLine() {
    return args();
}
void setCommandLine(int argc, char** argv) {
    args().assign(argv, argv + argc);
}

}  // namespace hrad::cli

int main(int argc, char** argv) {
    using namespace hrad::cli;
    setCommandLine(argc, argv);

    CLI::App app{"hrad " HRAD_VERSION
                 " - hierarchical radiosity research code: solve a scene with a uniform, "
                 "progressive, adaptive or hierarchical method and inspect the result in "
                 "ParaView",
                 "hrad"};
    app.set_version_flag("--version", HRAD_VERSION);
    app.require_subcommand(1);
    app.footer(
        "Run `hrad <command> --help` for the options of a command and their defaults.\n"
        "Exit codes: 0 success, 1 runtime or input error, 2 usage error.");

    std::vector<Command> commands = {addSolveCommand(app),     addCompareCommand(app),
                                     addReferenceCommand(app), addSamplePointsCommand(app),
                                     addInfoCommand(app),      addImageErrorCommand(app)};
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }

    try {
        for (const Command& c : commands)
            if (c.app->parsed()) return c.run();
        return 2;
    } catch (const hrad::Error& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "hrad: error: %s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fflush(stdout);
        std::fprintf(stderr, "hrad: error: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "hrad: error: %s\n", e.what());
        return 1;
    }
}
