// Peak memory of the process, for stats.json and the benchmarks.
#pragma once

#include <cstddef>

namespace hrad {

/// Peak resident memory of this process in bytes (getrusage).
std::size_t peakMemoryBytes();

}  // namespace hrad
