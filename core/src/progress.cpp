// The progress display of the hrad program: a bar on a terminal, log lines
// elsewhere.
#include <hrad/core/log.h>
#include <hrad/core/progress.h>

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace hrad {

namespace {

std::string count(double n) {
    if (n >= 1e9) return fmt::format("{:.3g}G", n / 1e9);
    if (n >= 1e6) return fmt::format("{:.3g}M", n / 1e6);
    if (n >= 1e4) return fmt::format("{:.3g}k", n / 1e3);
    return fmt::format("{:.0f}", n);
}

std::string duration(double s) {
    if (!std::isfinite(s) || s < 0) return "?";
    if (s < 60) return fmt::format("{:.0f} s", std::ceil(s));
    const long m = long(s / 60.0);
    if (m < 60) return fmt::format("{}:{:02d}", m, int(s - 60.0 * m));
    return fmt::format("{}:{:02d}:{:02d}", m / 60, int(m % 60), int(s - 60.0 * m));
}

// "12.3k/51.2k pairs, 1.05M pairs/s, ETA 37 s"
std::string details(const Progress& p, double seconds) {
    const double rate = seconds > 0 ? double(p.done) / seconds : 0.0;
    const std::string unit = p.unit.empty() ? "" : " " + std::string(p.unit);
    std::string s =
        p.total ? fmt::format("{}/{}{}", count(double(p.done)), count(double(p.total)), unit)
                : fmt::format("{}{}", count(double(p.done)), unit);
    s += fmt::format(", {}{}/s", count(rate), unit);
    if (p.finished)
        s += fmt::format(", {:.1f} s", seconds);
    else if (p.total && rate > 0)
        s += ", ETA " + duration(double(p.total - std::min(p.done, p.total)) / rate);
    return s;
}

}  // namespace

ProgressCallback progressDisplay(double quietSeconds) {
    struct State {
        std::string phase;
        std::chrono::steady_clock::time_point start;
        int tenth = 0;
        double lastLine = 0;
        bool shown = false;
    };
    auto st = std::make_shared<State>();
    const bool tty = isatty(STDERR_FILENO) == 1;
    return [st, tty, quietSeconds](const Progress& p) {
        if (log().level() > spdlog::level::info) return;
        const auto now = std::chrono::steady_clock::now();
        if (p.phase != st->phase) {
            st->phase = std::string(p.phase);
            st->start = now;
            st->tenth = 0;
            st->lastLine = 0;
            st->shown = false;
        }
        const double t = std::chrono::duration<double>(now - st->start).count();
        if (t < quietSeconds && !st->shown) return;
        const double f = p.total ? std::min(1.0, double(p.done) / double(p.total)) : 0.0;
        if (tty) {
            std::string bar;
            if (p.total) {
                constexpr int kWidth = 24;
                const int full = int(f * kWidth);
                bar = fmt::format(" [{}{}] {:3.0f}%", std::string(std::size_t(full), '#'),
                                  std::string(std::size_t(kWidth - full), '.'), 100.0 * f);
            }
            std::fprintf(stderr, "\r\033[Khrad: %s%s %s%s", st->phase.c_str(), bar.c_str(),
                         details(p, t).c_str(), p.finished ? "\n" : "");
            std::fflush(stderr);
            st->shown = !p.finished;
            return;
        }
        const int tenth = int(std::floor(10.0 * f + 1e-9));
        if (p.finished) {
            if (st->shown) log().info("{}: done ({})", st->phase, details(p, t));
            st->shown = false;
            return;
        }
        const bool due = p.total ? tenth > st->tenth : t - st->lastLine >= 10.0;
        if (!due && st->shown) return;
        st->tenth = tenth;
        st->lastLine = t;
        st->shown = true;
        if (p.total)
            log().info("{}: {:3d}% ({})", st->phase, tenth * 10, details(p, t));
        else
            log().info("{}: {}", st->phase, details(p, t));
    };
}

}  // namespace hrad
