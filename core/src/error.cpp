#include <hrad/core/error.h>

#include <cstdio>
#include <cstdlib>

namespace hrad {

void assertionFailed(const char* expr, const char* file, int line, const std::string& msg) {
    std::fprintf(stderr, "hrad: internal error: assertion '%s' failed at %s:%d%s%s\n", expr, file,
                 line, msg.empty() ? "" : ": ", msg.c_str());
    std::abort();
}

}  // namespace hrad
