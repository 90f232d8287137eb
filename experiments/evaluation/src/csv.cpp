#include <hrad/core/error.h>
#include <hrad/core/obj_loader.h>
#include <hrad/evaluation/csv.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hrad::evaluation {

namespace {

std::vector<std::string> splitCsvLine(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : line) {
        if (c == ',') {
            out.push_back(cur);
            cur.clear();
        } else if (c != '\r') {
            cur.push_back(c);
        }
    }
    out.push_back(cur);
    for (std::string& s : out) {
        const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
        s = b == std::string::npos ? "" : s.substr(b, e - b + 1);
    }
    return out;
}

}  // namespace

Csv readCsv(const std::string& path) {
    // Bounded and checked for binary data before any line is split.
    std::istringstream in(readTextFile(path, "points file"));
    Csv csv;
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
        ++n;
        if (line.find('\0') != std::string::npos)
            throw InputError(path, n, "binary data, not a CSV file");
        if (line.empty() || line[0] == '#') continue;
        auto cells = splitCsvLine(line);
        if (csv.header.empty()) {
            // A repeated name would make column() pick one of two values silently.
            for (std::size_t c = 0; c < cells.size(); ++c)
                for (std::size_t d = 0; d < c; ++d)
                    if (cells[c] == cells[d])
                        throw InputError(path, n,
                                         fmt::format("column '{}' appears twice in the header "
                                                     "(columns {} and {})",
                                                     cells[c], d + 1, c + 1));
            csv.header = std::move(cells);
            csv.headerLine = n;
            continue;
        }
        if (cells.size() != csv.header.size())
            throw InputError(
                path, n,
                fmt::format("{} columns, the header has {}", cells.size(), csv.header.size()));
        csv.rows.push_back(std::move(cells));
        csv.lines.push_back(n);
    }
    if (csv.header.empty()) throw InputError(path, 0, "empty points file: a header line is needed");
    return csv;
}

double csvNumber(const std::string& s, const std::string& file, int line, const std::string& col) {
    double v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
        throw InputError(file, line,
                         fmt::format("column '{}': '{}' is not a finite number", col, s));
    return v;
}

int Csv::column(const std::string& name, const std::string& file) const {
    for (std::size_t c = 0; c < header.size(); ++c)
        if (header[c] == name) return int(c);
    throw InputError(file, headerLine, fmt::format("the header has no column '{}'", name));
}

}  // namespace hrad::evaluation
