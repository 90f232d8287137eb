#include <hrad/core/option_fields.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace hrad {

std::string shortNumber(double x) {
    if (x == std::floor(x) && std::abs(x) < 1e15) return fmt::format("{}", std::int64_t(x));
    return fmt::format("{}", x);
}

std::string rangeText(const FieldSpec& s) {
    const bool hasMin = std::isfinite(s.min), hasMax = std::isfinite(s.max);
    if (!s.choices.empty()) return fmt::format("{}", fmt::join(s.choices, ", "));
    if (hasMin && hasMax)
        return fmt::format("{}{}, {}]", s.minExclusive ? "(" : "[", shortNumber(s.min),
                           shortNumber(s.max));
    if (hasMin) return fmt::format("{} {}", s.minExclusive ? ">" : ">=", shortNumber(s.min));
    if (hasMax) return fmt::format("<= {}", shortNumber(s.max));
    return "";
}

std::string closestName(const std::string& given, const std::vector<std::string>& names) {
    // Levenshtein distance; a name within a third of its length (at least 2)
    // is a likely misspelling.
    const auto distance = [](const std::string& a, const std::string& b) {
        std::vector<std::size_t> row(b.size() + 1);
        for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
        for (std::size_t i = 1; i <= a.size(); ++i) {
            std::size_t diag = row[0];
            row[0] = i;
            for (std::size_t j = 1; j <= b.size(); ++j) {
                const std::size_t up = row[j];
                row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
                diag = up;
            }
        }
        return row[b.size()];
    };
    std::string best;
    std::size_t bestD = std::numeric_limits<std::size_t>::max();
    for (const std::string& n : names) {
        const std::size_t d = distance(given, n);
        if (d < bestD) {
            bestD = d;
            best = n;
        }
    }
    const std::size_t allowed = std::max<std::size_t>(2, given.size() / 3);
    return bestD <= allowed ? best : std::string();
}

}  // namespace hrad
