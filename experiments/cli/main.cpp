// The `hrad` command line: solve, compare, reference, sample-points, info,
// image-error, convert.
//
// Exit codes: 0 success, 1 a runtime or input error (the message names the
// file and line where there is one), 2 a usage error, 130 / 143 interrupted
// by SIGINT / SIGTERM (the output folder keeps its previous contents).
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/core/interrupt.h>

#include <cstdio>
#include <new>

#ifndef HRAD_VERSION
#define HRAD_VERSION "unknown"
#endif

int main(int argc, char** argv) {
    using namespace hrad::cli;
    // Before any thread starts, so that only the watcher takes the signals.
    hrad::installInterruptCleanup();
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
        "Exit codes: 0 success, 1 runtime or input error, 2 usage error, 130 / 143 "
        "interrupted by SIGINT / SIGTERM.");

    std::vector<Command> commands = {addSolveCommand(app),     addCompareCommand(app),
                                     addReferenceCommand(app), addSamplePointsCommand(app),
                                     addInfoCommand(app),      addImageErrorCommand(app),
                                     addConvertCommand(app)};
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // A misspelt option: name the closest one.
        for (const Command& c : commands)
            if (c.app->parsed()) {
                const std::string unknown = unknownOptionMessage(*c.app);
                if (unknown.empty()) continue;
                std::fprintf(stderr, "%s\n", unknown.c_str());
                return 2;
            }
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }

    // An interrupt removes the staging folder under a running command, which
    // may then fail; the watcher thread owns the exit code from then on.
    const auto fail = [](const char* what) {
        hrad::waitIfInterrupted();
        std::fflush(stdout);
        std::fprintf(stderr, "hrad: error: %s\n", what);
        return 1;
    };
    try {
        for (const Command& c : commands)
            if (c.app->parsed()) {
                const int rc = c.run();
                hrad::waitIfInterrupted();
                return rc;
            }
        return 2;
    } catch (const hrad::Error& e) {
        return fail(e.what());
    } catch (const std::bad_alloc&) {
        return fail("out of memory");
    } catch (const std::exception& e) {
        return fail(e.what());
    }
}
