// The methods of `hrad`, by name. A new method is a file defining its
// MethodRunner (mapping MethodOptions onto its library options), its
// declaration in runners.h and one line in the table below.
#include "runners.h"

#include <hrad/core/error.h>
#include <hrad/core/option_fields.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

namespace hrad::methods {

const std::vector<Method>& registeredMethods() {
    static const std::vector<Method> table = {
        {"uniform", &runUniform},
        {"progressive", &runProgressive},
        {"adaptive", &runAdaptive},
        {"hierarchical", &runHierarchical},
        {"hierarchical-dm", &runHierarchicalDM},
    };
    return table;
}

const std::vector<std::string>& methodNames() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const Method& m : registeredMethods()) n.push_back(m.name);
        return n;
    }();
    return names;
}

const Method* findMethod(const std::string& name) {
    const auto& all = registeredMethods();
    const auto it =
        std::find_if(all.begin(), all.end(), [&](const Method& m) { return m.name == name; });
    return it == all.end() ? nullptr : &*it;
}

MethodResult runMethod(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                       const Snapshot& snapshot, const ProgressCallback& progress) {
    const Method* m = findMethod(o.method);
    if (m == nullptr) {
        const std::string close = closestName(o.method, methodNames());
        throw Error(fmt::format("unknown method '{}'{} (choose from {})", o.method,
                                close.empty() ? "" : fmt::format(", did you mean '{}'?", close),
                                fmt::join(methodNames(), ", ")));
    }
    return m->run(o, scene, vis, snapshot, progress);
}

}  // namespace hrad::methods
