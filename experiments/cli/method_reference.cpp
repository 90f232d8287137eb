#include "method_reference.h"

#include <hrad/core/error.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace hrad::cli {
using namespace hrad::evaluation;
using namespace hrad::solvers;

namespace fs = std::filesystem;

bool isMethodReference(const std::string& s) {
    const std::string name = s.substr(0, s.find(':'));
    return std::find(methodNames().begin(), methodNames().end(), name) != methodNames().end() &&
           !fs::exists(s);
}

MethodReference parseMethodReference(const std::string& spec, const std::string& what) {
    MethodReference r;
    r.spec = spec;
    const auto colon = spec.find(':');
    const std::string method = spec.substr(0, colon);
    if (std::find(methodNames().begin(), methodNames().end(), method) == methodNames().end())
        throw Error(fmt::format("{} {}: unknown method '{}'", what, spec, method));

    // The rest becomes command-line arguments of a scratch parser with every
    // method option, so a reference accepts exactly what `hrad solve` does.
    std::vector<std::string> args = {"--method", method};
    const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
    if (colon != std::string::npos && rest.empty())
        throw Error(fmt::format("{} {}: nothing after ':'", what, spec));
    std::stringstream ss(rest);
    std::string item;
    for (bool first = true; std::getline(ss, item, ','); first = false) {
        if (first && !item.empty() && item.find_first_not_of("0123456789") == std::string::npos) {
            args.insert(args.end(), {"--elements-per-patch", item});
            continue;
        }
        const auto eq = item.find('=');
        const std::string key = item.substr(0, eq);
        if (key.empty() || key == "method")
            throw Error(
                fmt::format("{} {}: '{}' is not KEY=VALUE with a method option", what, spec, item));
        args.push_back("--" + key);
        if (eq != std::string::npos) args.push_back(item.substr(eq + 1));
    }
    CLI::App parser("reference", "reference");
    addMethodOptions(parser, r.options);
    std::reverse(args.begin(), args.end());  // CLI11 takes a vector in reverse order
    try {
        parser.parse(args);
    } catch (const CLI::ParseError& e) {
        throw Error(
            fmt::format("{} {}: {} (keys are the long names of the method options of "
                        "`hrad solve --help`)",
                        what, spec, e.what()));
    }
    if (r.options.method != method)
        throw Error(fmt::format("{} {}: the method is given before ':'", what, spec));

    // Every method option by its long name with its value (as given, else
    // its default): two spellings of one value give one key.
    r.parameters = fieldValues(r.options);
    return r;
}

void addCacheOptions(CLI::App& app, CacheOptions& o) {
    app.add_option("--cache-dir", o.dir,
                   "Folder of cached reference solutions, keyed by the scene's content, the "
                   "version and every method parameter; default $XDG_CACHE_HOME/hrad or "
                   "~/.cache/hrad")
        ->group("Reference cache");
    app.add_flag("--no-cache", o.noCache,
                 "Solve the reference even if it is cached, and do not store it")
        ->group("Reference cache");
}

ReferenceSolution solveReference(const MethodReference& ref, const Scene& scene,
                                 const Visibility& vis, const CacheOptions& cache) {
    return cachedSolve(scene, {ref.options.method, ref.parameters, ref.spec}, cache, [&] {
        return std::move(runMethod(ref.options, scene, vis, {}, logProgress()).evaluated());
    });
}

ReferenceInput referenceFromMethod(const Scene& scene, const Visibility& vis,
                                   const std::string& spec, const std::string& pointsFile,
                                   const CacheOptions& cache, int threads) {
    MethodReference ref = parseMethodReference(spec, "--reference");
    ref.options.threads = threads;
    ReferenceInput in;
    in.file = spec;
    in.points = pointsFile.empty() ? samplePatchPoints(scene, 16, 1)
                                   : readSurfacePoints(readCsv(pointsFile), pointsFile, scene);
    const ReferenceSolution sol = solveReference(ref, scene, vis, cache);
    in.values = evaluateAt(scene, sol.solution, in.points).vertex;
    in.method = sol.toJson();
    in.method["spec"] = spec;
    in.method["points"] = pointsFile.empty() ? "16 per patch, seed 1" : pointsFile;
    return in;
}

}  // namespace hrad::cli
