// Logging to stderr through spdlog; stdout stays free for results.
#pragma once

#include <spdlog/spdlog.h>

namespace hrad {

/// The project's logger ("hrad", stderr). Progress is info, legal but odd
/// input is warn; `--quiet` raises the level to error.
spdlog::logger& log();
void setQuiet(bool quiet);

}  // namespace hrad
