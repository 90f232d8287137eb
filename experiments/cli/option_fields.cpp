#include "option_fields.h"

#include <hrad/core/log.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <thread>

namespace hrad::cli {

namespace {

bool hasMin(const FieldSpec& s) {
    return std::isfinite(s.min);
}
bool hasMax(const FieldSpec& s) {
    return std::isfinite(s.max);
}

std::string checkName(const FieldSpec& s) {
    if (s.min == 0 && !hasMax(s)) return s.minExclusive ? "POSITIVE" : "NONNEGATIVE";
    if (!hasMin(s) && !hasMax(s)) return "";
    return "in " + rangeText(s);
}

}  // namespace

namespace detail {

void addBool(CLI::App& app, bool& member, const FieldSpec& s) {
    const std::string name = std::string("--") + s.name;
    bool* target = &member;
    app.add_option(
           name,
           [target, name](const CLI::results_t& r) {
               bool ok = true;
               const bool v = parseBool(r.empty() ? std::string() : r.back(), ok);
               if (ok) *target = v;
               return ok;
           },
           s.doc + fmt::format(" (--no-{} for false)", s.name))
        ->expected(0, 1)
        ->option_text(fmt::format("BOOLEAN={}", member ? "true" : "false"))
        ->group(s.group);
    // Hidden from --help: the doc above names it.
    app.add_flag_callback(std::string("--no-") + s.name, [target] { *target = false; })->group("");
}

void addText(CLI::App& app, std::string& member, const FieldSpec& s) {
    CLI::Option* opt = app.add_option(std::string("--") + s.name, member, s.doc)
                           ->capture_default_str()
                           ->group(s.group);
    if (!s.choices.empty()) {
        if (s.ignoreCase)
            opt->check(CLI::IsMember(s.choices, CLI::ignore_case));
        else
            opt->check(CLI::IsMember(s.choices));
    }
}

void addChoice(CLI::App& app, const FieldSpec& s, const std::string& defaultName,
               std::function<void(const std::string&)> set) {
    CLI::Option* opt =
        app.add_option_function<std::string>(std::string("--") + s.name, std::move(set), s.doc)
            ->default_str(defaultName)
            ->group(s.group);
    if (s.ignoreCase)
        opt->check(CLI::IsMember(s.choices, CLI::ignore_case));
    else
        opt->check(CLI::IsMember(s.choices));
}

}  // namespace detail

bool parseBool(const std::string& s, bool& ok) {
    std::string l = s;
    std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
    ok = true;
    if (l.empty() || l == "true" || l == "1" || l == "yes" || l == "on") return true;
    if (l == "false" || l == "0" || l == "no" || l == "off") return false;
    ok = false;
    return false;
}

CLI::Validator numberCheck(const FieldSpec& s) {
    const FieldSpec range = s;
    return CLI::Validator(
        [range](std::string& text) -> std::string {
            char* end = nullptr;
            const double x = std::strtod(text.c_str(), &end);
            if (text.empty() || end == nullptr || *end != '\0')
                return fmt::format("'{}' is not a number", text);
            if (!std::isfinite(x)) return fmt::format("'{}' is not a finite number", text);
            const bool low = range.minExclusive ? x <= range.min : x < range.min;
            if (low || x > range.max)
                return fmt::format("must be {}, not {}",
                                   hasMin(range) && hasMax(range) ? "within " + rangeText(range)
                                                                  : rangeText(range),
                                   text);
            return {};
        },
        checkName(s));
}

CLI::Validator finiteNumber(double min, double max, bool minExclusive) {
    FieldSpec s;
    s.min = min;
    s.max = max;
    s.minExclusive = minExclusive;
    return numberCheck(s);
}

std::string suggestOption(const CLI::App& app, std::string given) {
    given = given.substr(0, given.find('='));
    while (!given.empty() && given.front() == '-') given.erase(0, 1);
    std::vector<std::string> names;
    for (const CLI::Option* opt : app.get_options())
        for (const std::string& n : opt->get_lnames()) names.push_back(n);
    const std::string best = closestName(given, names);
    return best.empty() ? std::string() : fmt::format(" (did you mean --{}?)", best);
}

int capThreads(int requested, const std::string& what) {
    const int cores = std::max(1, int(std::thread::hardware_concurrency()));
    const int most = 4 * cores;
    if (requested <= most) return requested;
    log().warn("{} {} capped at {} (4x the {} cores)", what, requested, most, cores);
    return most;
}

std::string threadsSource(const std::vector<std::string>& fromScene) {
    return std::find(fromScene.begin(), fromScene.end(), "threads") != fromScene.end()
               ? "the scene file's threads ="
               : "--threads";
}

}  // namespace hrad::cli
