#include <hrad/core/peak_memory.h>

#include <sys/resource.h>

namespace hrad {

std::size_t peakMemoryBytes() {
    rusage ru{};
    if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
    return std::size_t(ru.ru_maxrss) * 1024;  // Linux reports kilobytes
}

}  // namespace hrad
