#include <hrad/core/log.h>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace hrad {

spdlog::logger& log() {
    static std::shared_ptr<spdlog::logger> logger = [] {
        auto l = spdlog::stderr_color_mt("hrad");
        l->set_pattern("hrad: %^%l%$: %v");
        l->set_level(spdlog::level::info);
        return l;
    }();
    return *logger;
}

void setQuiet(bool quiet) {
    log().set_level(quiet ? spdlog::level::err : spdlog::level::info);
}

}  // namespace hrad
