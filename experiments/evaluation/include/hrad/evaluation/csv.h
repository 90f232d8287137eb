// The CSV tables of surface points and reference values (`hrad sample-points`,
// `hrad reference`): a header line, then one row per point.
#pragma once

#include <string>
#include <vector>

namespace hrad::evaluation {

/// A CSV table with a header line; `#` lines and blank lines are skipped.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::vector<int> lines;  ///< source line of each row
    int headerLine = 1;      ///< source line of the header
    /// Index of column `name`; an InputError naming `file` if absent.
    int column(const std::string& name, const std::string& file) const;
};

/// Read `path`; an InputError naming the file (and line) for a missing,
/// unreadable or binary file, a folder, a missing header, a repeated column
/// name or a row whose column count differs from the header's. A header
/// without rows is a valid table.
Csv readCsv(const std::string& path);

/// The cell as a finite number; an InputError naming file, line and column.
double csvNumber(const std::string& cell, const std::string& file, int line,
                 const std::string& column);

}  // namespace hrad::evaluation
