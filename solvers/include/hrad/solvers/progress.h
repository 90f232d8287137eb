// Progress reporting from long solver phases to the caller (the CLI's progress
// line, a log).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

namespace hrad {

/// Called with the name of the running phase ("form factors", "solve",
/// "shooting", ...) and its completed fraction in [0, 1]. Calls may come from
/// worker threads but never concurrently (they are serialised by a mutex),
/// at most about a hundred times per phase. An empty function is never called.
using ProgressCallback = std::function<void(std::string_view phase, double fraction)>;

/// Thread-safe adapter: counts work units done and calls the callback each
/// time another percent is complete.
class ProgressReporter {
  public:
    ProgressReporter(const ProgressCallback& cb, std::string_view phase, std::uint64_t total)
        : cb_(cb), phase_(phase), total_(total ? total : 1) {}

    void advance(std::uint64_t units) {
        if (!cb_) return;
        const std::uint64_t done = done_.fetch_add(units, std::memory_order_relaxed) + units;
        const std::uint64_t percent = done * 100 / total_;
        if (percent <= reported_.load(std::memory_order_relaxed)) return;
        std::lock_guard lock(mutex_);
        if (percent <= reported_.load(std::memory_order_relaxed)) return;
        reported_.store(percent, std::memory_order_relaxed);
        cb_(phase_, std::min(1.0, double(done) / double(total_)));
    }

  private:
    const ProgressCallback& cb_;
    std::string phase_;
    std::uint64_t total_;
    std::atomic<std::uint64_t> done_{0};
    std::atomic<std::uint64_t> reported_{0};
    std::mutex mutex_;
};

}  // namespace hrad
