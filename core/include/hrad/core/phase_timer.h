// Wall-clock timings of a run's phases (load, solve, output, ...).
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace hrad {

/// Wall-clock phase timings, reported in stats.json.
class PhaseTimer {
  public:
    void start(const std::string& phase);
    void stop();
    /// Add `seconds` to `phase`, timed elsewhere (a solve handed in to be written).
    void add(const std::string& phase, double seconds);
    nlohmann::json toJson() const;
    double seconds(const std::string& phase) const;

  private:
    std::vector<std::pair<std::string, double>> phases_;
    std::string current_;
    std::chrono::steady_clock::time_point t0_;
};

}  // namespace hrad
