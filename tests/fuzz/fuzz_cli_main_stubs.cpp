// main.cpp of the hrad program, which defines these, is not part of the fuzz
// targets that link the command-line readers (hrad_fuzz_cli).
#include "commands.h"

namespace hrad::cli {

const std::vector<std::string>& commandLine() {
    static const std::vector<std::string> args{"hrad"};
    return args;
}

void setCommandLine(int, char**) {}

}  // namespace hrad::cli
