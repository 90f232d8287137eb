// Test helper: how far two loadings of one scene solve apart.
#pragma once

#include <hrad/core/scene.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/uniform_method.h>

#include <gtest/gtest.h>

#include <cmath>

namespace hrad::test {

/// Relative area-weighted L2 difference of the element radiosities of `a`
/// and `b`, solved by the uniform method with four elements per patch. The
/// two scenes must hold the same patches in the same order.
inline double uniformRelativeDifference(const Scene& a, const Scene& b) {
    solvers::UniformMethodOptions o;
    o.mesh.elementsPerPatch = 4;
    const MeshSolution sa = solveUniform(a, Visibility(a), o);
    const MeshSolution sb = solveUniform(b, Visibility(b), o);
    EXPECT_EQ(sa.size(), sb.size());
    if (sa.size() != sb.size()) return INFINITY;
    double diff = 0, norm = 0;
    for (std::size_t e = 0; e < sa.size(); ++e) {
        const Color d = sa.radiosity[e] - sb.radiosity[e];
        diff += sa.area[e] * glm::dot(d, d);
        norm += sa.area[e] * glm::dot(sa.radiosity[e], sa.radiosity[e]);
    }
    EXPECT_GT(norm, 0);
    return std::sqrt(diff / norm);
}

}  // namespace hrad::test
