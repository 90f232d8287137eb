// Properties of the assembled form-factor matrix: row sums and reciprocity in
// a closed cube, determinism, and the memory limit.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/form_factor_matrix.h>
#include <hrad/solvers/radiosity_solvers.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

using namespace hrad;
using namespace hrad::solvers;

namespace {

UniformMesh meshOf(const Scene& s, int perPatch) {
    UniformMeshOptions o;
    o.elementsPerPatch = perPatch;
    return buildUniformMesh(s, o);
}

}  // namespace

TEST(FormFactorMatrix, ClosedCubeRowSumsAreOne) {
    // All energy leaving an element of a closed cube arrives somewhere. Each
    // factor is within the quadrature's relative tolerance, hence so is the sum.
    const Scene s = furnaceScene();
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 9);
    const FormFactorOptions opts;
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh, opts);
    ASSERT_EQ(f.n, 54u);
    for (std::size_t i = 0; i < f.n; ++i) EXPECT_NEAR(f.rowSum(i), 1.0, opts.quadratureTolerance);
    // Elements of one face never exchange energy: 45 others per row at most.
    for (std::size_t i = 0; i < f.n; ++i) EXPECT_EQ(f.rowOffset[i + 1] - f.rowOffset[i], 45u);
}

TEST(FormFactorMatrix, ClosedCubeReciprocity) {
    // A_i F_ij = A_j F_ji. Both sides are computed independently (receiver i,
    // then receiver j), each within the quadrature tolerance of the truth.
    const Scene s = furnaceScene(2.0);
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 9);
    const FormFactorOptions opts;
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh, opts);
    for (std::size_t i = 0; i < f.n; ++i)
        for (std::uint64_t k = f.rowOffset[i]; k < f.rowOffset[i + 1]; ++k) {
            const std::size_t j = f.column[k];
            const double a = mesh.area[i] * f.value[k], b = mesh.area[j] * f.at(j, i);
            ASSERT_GT(b, 0.0) << "pattern not symmetric at " << i << ", " << j;
            EXPECT_NEAR(a, b, 2.0 * opts.quadratureTolerance * std::max(a, b));
        }
}

TEST(FormFactorMatrix, HemicubeRowSumsInClosedCube) {
    // Every pixel of a hemicube inside a closed cube sees a surface, so a row
    // sums to the hemicube's total delta form factor (a few pixels may slip
    // through the cube's edges).
    const Scene s = furnaceScene();
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 4);
    FormFactorOptions opts;
    opts.method = FormFactorMethod::Hemicube;
    opts.hemicubeResolution = 32;
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh, opts);
    const Hemicube hc(opts.hemicubeResolution);
    double maxPixel = 0.0;
    for (const auto& p : hc.pixels()) maxPixel = std::max(maxPixel, p.dff);
    EXPECT_EQ(f.formFactors, mesh.size());
    EXPECT_EQ(f.rays, mesh.size() * hc.pixels().size());
    for (std::size_t i = 0; i < f.n; ++i) {
        EXPECT_LE(f.rowSum(i), hc.totalDeltaFormFactor() + 1e-12);
        EXPECT_GE(f.rowSum(i), hc.totalDeltaFormFactor() - 4 * maxPixel);
    }
}

TEST(FormFactorMatrix, PartlyOccludedFactorWeighsRaysByTheKernel) {
    // Floor [0,1]^2 facing up, wall x = 0 facing +x, and a low blocker at
    // x = 0.5 that stops the far point pairs only: the plain fraction of
    // unblocked rays times the unoccluded factor is about 20% too dark here
    // (weighted_visibility.h); the matrix's factors must be the occluded
    // ones, both ways.
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);
    s.addPatch({{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}}, 0);
    s.addPatch({{0.5, -1, 0}, {0.5, 2, 0}, {0.5, 2, 0.25}, {0.5, -1, 0.25}}, 0);
    const Visibility vis(s);
    const UniformMesh mesh = patchMesh(s);
    FormFactorOptions opts;
    opts.shadowRays = 4096;
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh, opts);
    const Estimate mc =
        monteCarloFormFactor(s.patches[0].vertices, s.patches[0].normal(), s.patches[1].vertices,
                             s.patches[1].normal(), 400000, 9, &vis, 0, 1);
    // 4096 stratified rays give the ratio to well under 1%; the Monte Carlo
    // estimate has its own standard error.
    const double tol = 4 * mc.standardError + 0.01 * mc.value;
    EXPECT_NEAR(f.at(0, 1), mc.value, tol);
    EXPECT_NEAR(mesh.area[1] * f.at(1, 0), mesh.area[0] * mc.value, tol);
}

TEST(FormFactorMatrix, QuadratureCountsRaysAndFactors) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 4);
    FormFactorOptions opts;
    opts.shadowRays = 8;
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh, opts);
    EXPECT_EQ(f.formFactors, 2 * f.pairs);
    EXPECT_LE(f.rays, 8 * f.pairs);  // pairs with no unoccluded exchange cast none
    EXPECT_GT(f.rays, 4 * f.pairs);
    EXPECT_LE(f.nonzeros(), 2 * f.pairs);
    // An open box: energy escapes through the front, never more than all of
    // it, up to the quadrature tolerance and the spread of 8 kernel-weighted
    // rays per pair (a ratio estimator; about 1e-3 over a row here).
    for (std::size_t i = 0; i < f.n; ++i)
        EXPECT_LE(f.rowSum(i), 1.0 + opts.quadratureTolerance + 5e-3);
}

TEST(FormFactorMatrix, IdenticalForAnyThreadCount) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 4);
    for (FormFactorMethod m : {FormFactorMethod::Quadrature, FormFactorMethod::Hemicube}) {
        FormFactorOptions opts;
        opts.method = m;
        opts.hemicubeResolution = 32;
        FormFactorMatrix f1, f2;
        {
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
            f1 = assembleFormFactors(s, vis, mesh, opts);
        }
        {
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
            f2 = assembleFormFactors(s, vis, mesh, opts);
        }
        EXPECT_EQ(f1.rowOffset, f2.rowOffset) << toString(m);
        EXPECT_EQ(f1.column, f2.column) << toString(m);
        EXPECT_EQ(f1.value, f2.value) << toString(m);
        EXPECT_EQ(f1.rays, f2.rays) << toString(m);
    }
}

TEST(FormFactorMatrix, TransposeAndLookup) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 1);
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh);
    const FormFactorMatrix t = transposed(f);
    ASSERT_EQ(t.nonzeros(), f.nonzeros());
    for (std::size_t i = 0; i < f.n; ++i)
        for (std::size_t j = 0; j < f.n; ++j) EXPECT_EQ(f.at(i, j), t.at(j, i));
}

TEST(FormFactorMatrix, MemoryLimitIsRefusedUpFront) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 36);
    for (FormFactorMethod m : {FormFactorMethod::Quadrature, FormFactorMethod::Hemicube}) {
        FormFactorOptions opts;
        opts.method = m;
        opts.memoryLimit = std::size_t(1) << 20;
        const std::uint64_t rays = vis.raysCast();
        try {
            assembleFormFactors(s, vis, mesh, opts);
            FAIL() << "no error for " << toString(m);
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find("fewer elements"), std::string::npos) << msg;
            EXPECT_NE(msg.find("max edge"), std::string::npos) << msg;
            EXPECT_NE(msg.find("--max-memory"), std::string::npos) << msg;
        }
        EXPECT_EQ(vis.raysCast(), rays) << "work was done before refusing";
    }
}

TEST(FormFactorMatrix, BadOptionsAreErrors) {
    const Scene s = furnaceScene();
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 1);
    FormFactorOptions opts;
    opts.quadratureOrder = 0;
    EXPECT_THROW(assembleFormFactors(s, vis, mesh, opts), Error);
    EXPECT_THROW(parseFormFactorMethod("radiance"), Error);
    EXPECT_EQ(parseFormFactorMethod("hemicube"), FormFactorMethod::Hemicube);
}
