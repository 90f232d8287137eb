// Options declared once. An options struct lists its fields in a member
//
//   template <class V> void fields(V&& v) { v(member, FieldSpec{...}); ... }
//
// and everything that needs the list derives from it: the command line's
// registration with its help text and range checks (experiments/cli), the
// values for stats.json and the reference-cache key (fieldValues), and the
// option table of the README (fieldsMarkdown, printed by `hrad solve
// --help-options-markdown`). A library declares the fields of its own options
// struct in its header; this header keeps it free of any command-line parser.
#pragma once

#include <nlohmann/json.hpp>

#include <concepts>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace hrad {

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
    /// Declared by the caller under the same name: an option several methods
    /// share (shadow rays, tolerance, ...) or a setting the caller maps from
    /// one of its own. It is recorded by fieldsJson, not registered again
    /// (ownFields).
    bool shared = false;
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

/// The valid values of `s` in words: its choices ("a, b"), or its range as
/// short numbers ("[1, 16]", "> 0", ">= 0"); "" when anything goes.
std::string rangeText(const FieldSpec& s);

/// The shortest decimal that reads back as x ("1e+20", "0.5", "1048576").
std::string shortNumber(double x);

/// A field is a number, a boolean, a string or an enumeration with
/// `toString(e)` and `fromString(text, e)` found by argument-dependent lookup
/// (its FieldSpec lists the names as choices).
template <class T>
concept NamedEnum = std::is_enum_v<T> && requires(T e, std::string_view s) {
    { toString(e) } -> std::convertible_to<std::string_view>;
    fromString(s, e);
};

/// A field's value as text ("true", "0.5", "bounds").
template <class T>
std::string fieldText(const T& member) {
    if constexpr (std::is_same_v<T, bool>)
        return member ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>)
        return member;
    else if constexpr (NamedEnum<T>)
        return std::string(toString(member));
    else
        return nlohmann::json(member).dump();
}

/// Every field's current value by long name (numbers as numbers, booleans as
/// booleans, enumerations by name): what stats.json records and the
/// reference cache is keyed by.
template <class Options>
nlohmann::json fieldValues(Options& opts) {
    nlohmann::json j = nlohmann::json::object();
    opts.fields([&j]<class T>(T& member, const FieldSpec& s) {
        if constexpr (NamedEnum<T>)
            j[s.name] = std::string(toString(member));
        else
            j[s.name] = member;
    });
    return j;
}

/// The fields of a library's options struct under their long names with
/// '-' as '_' ("linear_push"), the keys of stats.json: what the library's
/// toJson() writes.
template <class Options>
nlohmann::json fieldsJson(Options opts) {
    nlohmann::json j = nlohmann::json::object();
    opts.fields([&j]<class T>(T& member, const FieldSpec& s) {
        std::string key = s.name;
        for (char& c : key)
            if (c == '-') c = '_';
        if constexpr (NamedEnum<T>)
            j[key] = std::string(toString(member));
        else
            j[key] = member;
    });
    return j;
}

/// The visitor `v` restricted to the fields that are not shared: how a
/// caller that declares the shared ones itself lists a library's fields.
template <class V>
auto ownFields(V& v) {
    return [&v]<class T>(T& member, const FieldSpec& s) {
        if (!s.shared) v(member, s);
    };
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
        const std::string def = fieldText(member);
        std::string doc = s.doc;
        for (char& c : doc)
            if (c == '|') c = '/';
        std::string name = std::string("`--") + s.name + "`";
        if constexpr (std::is_same_v<T, bool>) name += " / `--no-" + std::string(s.name) + "`";
        out += "| " + name + " | " + def + " | " + s.unit + " | " + rangeText(s) + " | " + doc +
               " |\n";
    });
    return out;
}

/// The name among `names` closest to `given` by edit distance, if it is
/// close enough to be a likely misspelling; else "".
std::string closestName(const std::string& given, const std::vector<std::string>& names);

}  // namespace hrad
