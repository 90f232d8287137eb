#include <hrad/core/phase_timer.h>

#include <algorithm>

namespace hrad {

void PhaseTimer::start(const std::string& phase) {
    if (!current_.empty()) stop();
    current_ = phase;
    t0_ = std::chrono::steady_clock::now();
}

void PhaseTimer::stop() {
    if (current_.empty()) return;
    add(current_, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
    current_.clear();
}

void PhaseTimer::add(const std::string& phase, double seconds) {
    auto it = std::find_if(phases_.begin(), phases_.end(),
                           [&](const auto& p) { return p.first == phase; });
    if (it == phases_.end())
        phases_.emplace_back(phase, seconds);
    else
        it->second += seconds;
}

nlohmann::json PhaseTimer::toJson() const {
    nlohmann::json j = nlohmann::json::object();
    double total = 0.0;
    for (const auto& [name, s] : phases_) {
        j[name] = s;
        total += s;
    }
    j["total"] = total;
    return j;
}

double PhaseTimer::seconds(const std::string& phase) const {
    if (phase == "total") {
        double total = 0.0;
        for (const auto& p : phases_) total += p.second;
        return total;
    }
    for (const auto& p : phases_)
        if (p.first == phase) return p.second;
    return 0.0;
}

}  // namespace hrad
