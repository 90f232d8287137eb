// The method and run options on the command line, the [options] table of
// scene files, and the options recorded in stats.json.
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/mgf_loader.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/path_reference.h>
#include <hrad/solvers/uniform_method.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace hrad::cli {
using namespace hrad::solvers;

void addSceneLoadOptions(CLI::App& app, SceneLoadOptions& o) {
    const int divisions = MgfOptions{}.quarterDivisions;
    app.add_option_function<int>(
           "--mgf-divisions", [&o](int v) { o.mgfDivisions = v; },
           fmt::format("MGF input: divisions per quarter circle of sph, cyl, cone, ring and torus "
                       "(as Radiance's mgflib; default {}, {} segments around; also the scene "
                       "file's [options] key)",
                       divisions, 4 * divisions))
        ->default_str(std::to_string(divisions))
        ->check(CLI::Range(1, 1000))
        ->group("Scene");
    app.add_option_function<double>(
           "--mgf-clamp-reflectance", [&o](double v) { o.mgfClampReflectance = v; },
           "MGF input: read a reflectance rd of 1 or more (refused by default: it creates "
           "energy) as this value in (0, 1), with one warning naming the materials; also the "
           "scene file's [options] key")
        ->check(CLI::Validator(
            [](std::string& s) -> std::string {
                char* end = nullptr;
                const double v = std::strtod(s.c_str(), &end);
                const bool ok = end != s.c_str() && *end == '\0' && v > 0 && v < 1;
                return ok ? std::string() : "must be a number in (0, 1), got " + s;
            },
            "in (0, 1)"))
        ->group("Scene");
}

void addMethodOptions(CLI::App& app, MethodOptions& o) {
    registerFields(app, o);
    app.add_flag_callback(
           "--help-options-markdown",
           [] {
               std::fputs(fieldsMarkdown(MethodOptions{}).c_str(), stdout);
               std::fputs(fieldsMarkdown(RunOptions{}).c_str(), stdout);
               throw CLI::Success();
           },
           "Print the method and run options as a Markdown table (the README's) and exit")
        ->group("Method");
}

void addPathReferenceOptions(CLI::App& app, PathReferenceOptions& o) {
    const std::string pg = "Path tracing";
    app.add_option("--min-paths", o.minPaths, "Paths per point before the target is checked")
        ->check(positiveNumber())
        ->capture_default_str()
        ->group(pg);
    app.add_option("--max-paths", o.maxPaths, "Most paths per point")
        ->check(positiveNumber())
        ->capture_default_str()
        ->group(pg);
    app.add_option("--target-error", o.targetRelError,
                   "Stop a point when its standard error falls below this fraction of its "
                   "radiosity (luminance); 0 = exactly --min-paths paths")
        ->check(nonNegativeNumber())
        ->capture_default_str()
        ->group(pg);
    app.add_option("--seed", o.seed, "Random seed")->capture_default_str()->group(pg);
}

void addRunOptions(CLI::App& app, RunOptions& o) {
    registerFields(app, o);
    app.add_flag("-q,--quiet", o.quiet, "No progress or warnings on stderr, errors only")
        ->group("Run");
}

std::vector<std::string> applySceneOptions(CLI::App& app, const SceneSource& src,
                                           const std::string& sceneArg) {
    std::vector<std::string> applied;
    for (const auto& [key, value] : src.options) {
        const auto line = src.optionLines.find(key);
        const int lineNo = line == src.optionLines.end() ? 0 : line->second;
        CLI::Option* opt = app.get_option_no_throw("--" + key);
        if (opt == nullptr || key == "help")
            throw InputError(sceneArg, lineNo,
                             fmt::format("[options]: unknown option '{}'{} (see `hrad {} --help`)",
                                         key, suggestOption(app, key), app.get_name()));
        if (opt->count() > 0) continue;  // the command line wins
        // The command line gave the other spelling of a boolean (--no-NAME, --NAME).
        const bool negated = key.rfind("no-", 0) == 0;
        const CLI::Option* twin =
            app.get_option_no_throw(negated ? "--" + key.substr(3) : "--no-" + key);
        if (twin != nullptr && twin->count() > 0) continue;
        try {
            opt->add_result(value);
            opt->run_callback();
        } catch (const CLI::Error& e) {
            throw InputError(sceneArg, lineNo,
                             fmt::format("[options]: {} = '{}': {}", key, value, e.what()));
        }
        applied.push_back(key);
    }
    return applied;
}

namespace {

// A value as JSON: a number or boolean where the text is one, else a string.
nlohmann::json typedValue(const std::string& s) {
    if (s == "true") return true;
    if (s == "false") return false;
    if (!s.empty()) {
        char* end = nullptr;
        const double d = std::strtod(s.c_str(), &end);
        if (end && *end == '\0' && std::isfinite(d)) {
            if (d == std::floor(d) && std::abs(d) < 9e15 &&
                s.find_first_of(".eE") == std::string::npos)
                return std::int64_t(d);
            return d;
        }
    }
    return s;
}

/// A flag (--pfm, --quiet) takes no value: given it is true, else false.
bool isFlag(const CLI::Option& opt) {
    return opt.get_expected_max() == 0;
}

bool given(const CLI::App& app, const std::string& name) {
    const CLI::Option* opt = app.get_option_no_throw("--" + name);
    return opt != nullptr && opt->count() > 0;
}

}  // namespace

nlohmann::json parametersJson(const CLI::App& app, const std::vector<std::string>& fromScene,
                              const nlohmann::json& values) {
    nlohmann::json j = nlohmann::json::object();
    const auto inScene = [&](const std::string& n) {
        return std::find(fromScene.begin(), fromScene.end(), n) != fromScene.end();
    };
    for (const CLI::Option* opt : app.get_options()) {
        std::string name = opt->get_single_name();
        if (name.empty() || name.rfind("help", 0) == 0 || name == "h") continue;
        // The --no-NAME spelling of a field is recorded under NAME.
        if (opt->get_group().empty() && name.rfind("no-", 0) == 0 &&
            values.contains(name.substr(3)))
            continue;
        const bool cmd = given(app, name) || given(app, "no-" + name);
        const bool scene = inScene(name) || inScene("no-" + name);
        nlohmann::json value;
        if (values.contains(name)) {
            value = values[name];
        } else {
            std::string text;
            if (opt->count() > 0) {
                const auto& r = opt->results();
                for (std::size_t i = 0; i < r.size(); ++i) text += (i ? " " : "") + r[i];
                if (isFlag(*opt) && text.empty()) text = "true";
            } else {
                text = opt->get_default_str();
                if (isFlag(*opt) && text.empty()) text = "false";
            }
            value = typedValue(text);
        }
        j[name] = {{"value", value},
                   {"source", !cmd    ? "default"
                              : scene ? "scene file"
                                      : "command line"}};
    }
    return j;
}

nlohmann::json optionValues(MethodOptions& method, RunOptions& run) {
    nlohmann::json j = fieldValues(method);
    j.update(fieldValues(run));
    return j;
}

namespace {
std::vector<std::string>& args() {
    static std::vector<std::string> a;
    return a;
}
}  // namespace

const std::vector<std::string>& commandLine() {
    return args();
}
void setCommandLine(int argc, char** argv) {
    args().assign(argv, argv + argc);
}
void setCommandLine(std::vector<std::string> a) {
    args() = std::move(a);
}

std::string unknownOptionMessage(const CLI::App& app) {
    for (const std::string& arg : app.remaining())
        if (arg.rfind("--", 0) == 0) {
            const std::string hint = suggestOption(app, arg);
            if (!hint.empty())
                return fmt::format("hrad {}: unknown option {}{}", app.get_name(),
                                   arg.substr(0, arg.find('=')), hint);
        }
    return {};
}

ProgressCallback logProgress() {
    return progressDisplay();
}

}  // namespace hrad::cli
