// The runners of registry.cpp's table, one per method, defined in the file of
// their library (uniform_methods.cpp, hierarchical.cpp).
#pragma once

#include <hrad/methods/method.h>

namespace hrad::methods {

MethodResult runUniform(const MethodOptions&, const Scene&, const Visibility&, const Snapshot&,
                        const ProgressCallback&);
MethodResult runProgressive(const MethodOptions&, const Scene&, const Visibility&, const Snapshot&,
                            const ProgressCallback&);
MethodResult runAdaptive(const MethodOptions&, const Scene&, const Visibility&, const Snapshot&,
                         const ProgressCallback&);
MethodResult runHierarchical(const MethodOptions&, const Scene&, const Visibility&, const Snapshot&,
                             const ProgressCallback&);
MethodResult runHierarchicalDM(const MethodOptions&, const Scene&, const Visibility&,
                               const Snapshot&, const ProgressCallback&);

}  // namespace hrad::methods
