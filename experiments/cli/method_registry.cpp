// The methods of `hrad`, by name. A new method is a file defining its
// MethodRunner (mapping MethodOptions onto its library options) plus one
// declaration and one line in the table below.
#include "commands.h"

#include <hrad/core/error.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

namespace hrad::cli {

// methods.cpp
MethodResult runUniform(const MethodOptions&, const Scene&, const Visibility&, const Snapshot&,
                        const ProgressCallback&);
MethodResult runProgressive(const MethodOptions&, const Scene&, const Visibility&, const Snapshot&,
                            const ProgressCallback&);
MethodResult runAdaptive(const MethodOptions&, const Scene&, const Visibility&, const Snapshot&,
                         const ProgressCallback&);
// hierarchical.cpp
MethodResult runHierarchical(const MethodOptions&, const Scene&, const Visibility&, const Snapshot&,
                             const ProgressCallback&);
MethodResult runHierarchicalDM(const MethodOptions&, const Scene&, const Visibility&,
                               const Snapshot&, const ProgressCallback&);

const std::vector<Method>& methods() {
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
        for (const Method& m : methods()) n.push_back(m.name);
        return n;
    }();
    return names;
}

const Method* findMethod(const std::string& name) {
    const auto& all = methods();
    const auto it =
        std::find_if(all.begin(), all.end(), [&](const Method& m) { return m.name == name; });
    return it == all.end() ? nullptr : &*it;
}

MethodResult runMethod(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                       const Snapshot& snapshot, const ProgressCallback& progress) {
    const Method* m = findMethod(o.method);
    if (m == nullptr)
        throw Error(fmt::format("unknown method '{}' (choose from {})", o.method,
                                fmt::join(methodNames(), ", ")));
    return m->run(o, scene, vis, snapshot, progress);
}

}  // namespace hrad::cli
