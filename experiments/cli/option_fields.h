// Options declared once. An options struct lists its fields in a member
//
//   template <class V> void fields(V&& v) { v(member, FieldSpec{...}); ... }
//
// and everything that needs the list derives from it: the CLI11 registration
// with its help text and range checks (registerFields), the values for
// stats.json and the reference-cache key (fieldValues), and the option table
// of the README (fieldsMarkdown, printed by `hrad solve --help-options-markdown`).
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace hrad::cli {

/// One option: its long name on the command line and in scene files, where
/// --help shows it, what it does, its unit and its valid range. The default
/// is the member's initial value.
struct FieldSpec {
    const char* name = "";  ///< long name without "--"
    std::string group;      ///< --help section
    std::string doc;        ///< what it does, with the papers it follows
    const char* unit = "";  ///< "" for dimensionless values and counts
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool minExclusive = false;         ///< (min, max] instead of [min, max]
    std::vector<std::string> choices;  ///< the accepted words of a text option
    bool ignoreCase = false;           ///< choices compared case-insensitively
};

/// Range shorthands for FieldSpec initialisers.
inline FieldSpec positive(FieldSpec s) {
    s.min = 0;
    s.minExclusive = true;
    return s;
}
inline FieldSpec nonNegative(FieldSpec s) {
    s.min = 0;
    return s;
}
inline FieldSpec within(FieldSpec s, double lo, double hi) {
    s.min = lo;
    s.max = hi;
    return s;
}

/// A CLI11 check of a numeric value: finite (no nan, inf), and inside the
/// range of `s`, with the range printed as short numbers ("[1, 16]",
/// "at least 0"). Its name appears in --help (":POSITIVE", ":NONNEGATIVE",
/// ":in [1, 16]").
CLI::Validator numberCheck(const FieldSpec& s);
/// The same for an option declared outside a field list.
CLI::Validator finiteNumber(double min = -std::numeric_limits<double>::infinity(),
                            double max = std::numeric_limits<double>::infinity(),
                            bool minExclusive = false);
inline CLI::Validator positiveNumber() {
    return finiteNumber(0, std::numeric_limits<double>::infinity(), true);
}
inline CLI::Validator nonNegativeNumber() {
    return finiteNumber(0);
}

/// "true", "1", "yes", "on" (or nothing: the flag alone) -> true; "false",
/// "0", "no", "off" -> false; else false with ok = false.
bool parseBool(const std::string& s, bool& ok);

namespace detail {

template <class T>
constexpr bool isNumber = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

void addBool(CLI::App& app, bool& member, const FieldSpec& s);
void addText(CLI::App& app, std::string& member, const FieldSpec& s);
std::string rangeText(const FieldSpec& s);

}  // namespace detail

/// Declare every field of `opts` on `app`. Numbers take one value and are
/// range-checked; text takes one of its choices; a boolean NAME is
/// `--NAME [BOOLEAN]` (alone: true) and `--no-NAME` (false), the one
/// convention of every flag.
template <class Options>
void registerFields(CLI::App& app, Options& opts) {
    opts.fields([&app]<class T>(T& member, const FieldSpec& s) {
        if constexpr (std::is_same_v<T, bool>) {
            detail::addBool(app, member, s);
        } else if constexpr (std::is_same_v<T, std::string>) {
            detail::addText(app, member, s);
        } else {
            static_assert(detail::isNumber<T>, "a field is a number, a boolean or a string");
            app.add_option(std::string("--") + s.name, member, s.doc)
                ->check(numberCheck(s))
                ->capture_default_str()
                ->group(s.group);
        }
    });
}

/// Every field's current value by long name (numbers as numbers, booleans as
/// booleans): what stats.json records and the reference cache is keyed by.
template <class Options>
nlohmann::json fieldValues(Options& opts) {
    nlohmann::json j = nlohmann::json::object();
    opts.fields([&j]<class T>(T& member, const FieldSpec& s) { j[s.name] = member; });
    return j;
}

/// The long names of every field.
template <class Options>
std::vector<std::string> fieldNames(Options& opts) {
    std::vector<std::string> names;
    opts.fields([&names]<class T>(T&, const FieldSpec& s) { names.push_back(s.name); });
    return names;
}

/// A Markdown table of the fields: option, default, unit, range, meaning,
/// one row per field, grouped as in --help.
template <class Options>
std::string fieldsMarkdown(Options opts) {
    std::string out = "| option | default | unit | range | what |\n|---|---|---|---|---|\n";
    opts.fields([&out]<class T>(T& member, const FieldSpec& s) {
        std::string def;
        if constexpr (std::is_same_v<T, bool>)
            def = member ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>)
            def = member;
        else
            def = nlohmann::json(member).dump();
        std::string doc = s.doc;
        for (char& c : doc)
            if (c == '|') c = '/';
        std::string name = std::string("`--") + s.name + "`";
        if constexpr (std::is_same_v<T, bool>) name += " / `--no-" + std::string(s.name) + "`";
        out += "| " + name + " | " + def + " | " + s.unit + " | " + detail::rangeText(s) + " | " +
               doc + " |\n";
    });
    return out;
}

/// The name among `names` closest to `given` by edit distance, if it is
/// close enough to be a likely misspelling; else "".
std::string closestName(const std::string& given, const std::vector<std::string>& names);

/// A "did you mean --NAME?" suffix for an unknown option `given` ("--x" or
/// "x") among the long options of `app`; "" when none is close.
std::string suggestOption(const CLI::App& app, std::string given);

/// The thread count to use for `requested` (0 = all cores): at most four
/// times the cores, with a warning naming `what` when capped.
int capThreads(int requested, const std::string& what);
/// How a warning names the thread count: the scene file's `[options]
/// threads` when the scene file gave it (`fromScene`), else `--threads`.
std::string threadsSource(const std::vector<std::string>& fromScene);

}  // namespace hrad::cli
