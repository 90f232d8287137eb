// The command line of declared options (hrad/core/option_fields.h): the
// CLI11 registration of an options struct's fields with their help text and
// range checks (registerFields), and the suggestions for misspelt names.
#pragma once

#include <hrad/core/option_fields.h>

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace hrad::cli {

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
/// An enumeration: one of s.choices, stored by `set`.
void addChoice(CLI::App& app, const FieldSpec& s, const std::string& defaultName,
               std::function<void(const std::string&)> set);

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
        } else if constexpr (NamedEnum<T>) {
            T* target = &member;
            detail::addChoice(app, s, std::string(toString(member)),
                              [target](const std::string& text) { fromString(text, *target); });
        } else {
            static_assert(detail::isNumber<T>, "a field is a number, a boolean or a string");
            app.add_option(std::string("--") + s.name, member, s.doc)
                ->check(numberCheck(s))
                ->capture_default_str()
                ->group(s.group);
        }
    });
}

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
