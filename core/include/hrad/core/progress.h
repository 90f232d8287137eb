// Progress of long phases (form factors, refinement passes, final gather):
// counted by the workers, shown by the caller (a bar on a terminal, lines in
// a log).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

namespace hrad {

/// One report: `done` of `total` units of a phase (total 0: not known in
/// advance, e.g. the interactions of a refinement pass); `finished` once, at
/// the end.
struct Progress {
    std::string_view phase;  ///< "form factors", "refinement (pass 2)", "final gather", ...
    std::string_view unit;   ///< what is counted: "rows", "pairs", "interactions", "points"
    std::uint64_t done = 0, total = 0;
    bool finished = false;
};

/// Calls may come from worker threads but never concurrently, at most about
/// ten times a second per phase plus the final one. An empty function is
/// never called.
using ProgressCallback = std::function<void(const Progress&)>;

/// Thread-safe counter of a phase's work units: workers call advance() once
/// per chunk (an atomic add and a clock read, so chunks of ~1 us or more), the
/// callback hears of it at most ten times a second; the destructor (or
/// finish()) reports the end. Nothing here touches the results.
class ProgressReporter {
  public:
    ProgressReporter(const ProgressCallback& cb, std::string phase, std::uint64_t total,
                     std::string unit = "")
        : cb_(cb), phase_(std::move(phase)), unit_(std::move(unit)), total_(total) {}
    ProgressReporter(const ProgressReporter&) = delete;
    ProgressReporter& operator=(const ProgressReporter&) = delete;
    ~ProgressReporter() { finish(); }

    void advance(std::uint64_t units) {
        if (!cb_) return;
        const std::uint64_t done = done_.fetch_add(units, std::memory_order_relaxed) + units;
        const std::int64_t now = nowNs();
        if (now < next_.load(std::memory_order_relaxed)) return;
        std::unique_lock lock(mutex_, std::try_to_lock);
        if (!lock.owns_lock() || finished_) return;
        next_.store(now + kIntervalNs, std::memory_order_relaxed);
        cb_(Progress{phase_, unit_, done, total_, false});
    }

    /// Report the end (once); later advance() calls are not reported.
    void finish() {
        if (!cb_) return;
        std::lock_guard lock(mutex_);
        if (finished_) return;
        finished_ = true;
        const std::uint64_t done = done_.load(std::memory_order_relaxed);
        cb_(Progress{phase_, unit_, done, total_, true});
    }

  private:
    static constexpr std::int64_t kIntervalNs = 100'000'000;
    static std::int64_t nowNs() {
        return std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::steady_clock::now().time_since_epoch())
            .count();
    }

    const ProgressCallback& cb_;
    std::string phase_, unit_;
    std::uint64_t total_;
    std::atomic<std::uint64_t> done_{0};
    std::atomic<std::int64_t> next_{0};
    std::mutex mutex_;
    bool finished_ = false;
};

/// The display of the `hrad` program on stderr: nothing for a phase that
/// ends within `quietSeconds`; then, on a terminal, a bar redrawn in place
/// with the count, rate and ETA; otherwise plain log lines at every tenth
/// (every 10 s when the total is not known) and a last line with the rate.
/// Silent when the log level is above info (`--quiet`).
ProgressCallback progressDisplay(double quietSeconds = 2.0);

}  // namespace hrad
