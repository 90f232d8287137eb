// The method registry: every listed method runs through it on a small scene
// with a known answer, its observer sees the passes, and an unknown name
// fails with the list of methods and the closest one.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/visibility.h>
#include <hrad/methods/method.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace hrad;
using namespace hrad::methods;

namespace {

/// Options that keep every method cheap on the furnace (a closed cube of
/// six patches).
MethodOptions cheap(const std::string& method) {
    MethodOptions o;
    o.method = method;
    o.elementsPerPatch = 4;
    o.shadowRays = 4;
    o.maxPasses = 3;
    o.dm.gatherRays = 4;
    o.hierarchy.boundsEpsilon = 1e-3;  // coarse hierarchies: a few hundred leaves
    o.threads = 1;
    return o;
}

}  // namespace

TEST(MethodRegistry, NamesAreTheTableAndTheOptionChoices) {
    std::vector<std::string> table;
    for (const Method& m : registeredMethods()) table.push_back(m.name);
    EXPECT_EQ(table, methodNames());
    EXPECT_EQ(table, (std::vector<std::string>{"uniform", "progressive", "adaptive", "hierarchical",
                                               "hierarchical-dm"}));
    // --method offers exactly the registered names.
    std::vector<std::string> choices;
    MethodOptions o;
    o.fields([&]<class T>(T&, const FieldSpec& s) {
        if (std::string(s.name) == "method") choices = s.choices;
    });
    EXPECT_EQ(choices, methodNames());
    for (const std::string& n : methodNames()) {
        ASSERT_NE(findMethod(n), nullptr) << n;
        EXPECT_EQ(findMethod(n)->name, n);
    }
    EXPECT_EQ(findMethod("hierarchical_dm"), nullptr);
}

TEST(MethodRegistry, EveryMethodSolvesTheFurnace) {
    // Every face emits pi * Le = 1 and reflects 0.5 inside a closed cube:
    // B = 1 / (1 - 0.5) = 2 everywhere. The form factors of a closed cube
    // sum to one only up to the quadrature and the solvers stop at a
    // relative residual of about 1e-3 at the loosest (progressive's unshot
    // power), which the ambient term spreads; 2% holds all of them.
    const Scene scene = furnaceScene();
    const Visibility vis(scene);
    for (const std::string& name : methodNames()) {
        SCOPED_TRACE(name);
        const MethodResult r = runMethod(cheap(name), scene, vis);
        const MeshSolution& m = r.evaluated();
        ASSERT_FALSE(m.radiosity.empty());
        for (const Color& b : m.radiosity)
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(b[c], 2.0, 0.04);
        const bool hierarchical = name.rfind("hierarchical", 0) == 0;
        EXPECT_EQ(r.links.has_value(), hierarchical);
        EXPECT_EQ(r.display.has_value(), name == "hierarchical-dm");
        // The typed convergence figures are the numbers stats.json holds.
        const Convergence& c = m.convergence;
        EXPECT_EQ(c.residual, m.stats["residual"].get<double>());
        const nlohmann::json& energy = hierarchical ? m.stats["energy_balance"] : m.stats["energy"];
        EXPECT_EQ(c.relativeImbalance, energy["relative_imbalance"].get<double>());
        EXPECT_LT(c.relativeImbalance, 0.01);
        if (name == "progressive")
            EXPECT_EQ(c.unshotFraction, m.stats["unshot_fraction"].get<double>());
        else
            EXPECT_TRUE(std::isnan(c.unshotFraction));
    }
}

TEST(MethodRegistry, TheObserverSeesEveryPass) {
    const Scene scene = furnaceScene();
    const Visibility vis(scene);
    for (const std::string& name : {std::string("adaptive"), std::string("hierarchical")}) {
        SCOPED_TRACE(name);
        MethodOptions o = cheap(name);
        o.snapshotEvery = 1;
        std::vector<std::uint64_t> steps;
        runMethod(o, scene, vis, [&](const MeshSolution& s, std::uint64_t step) {
            EXPECT_FALSE(s.radiosity.empty());
            steps.push_back(step);
        });
        ASSERT_FALSE(steps.empty());
        EXPECT_TRUE(std::is_sorted(steps.begin(), steps.end()));
    }
}

TEST(MethodRegistry, UnknownNameNamesTheMethodsAndTheClosest) {
    const Scene scene = furnaceScene();
    const Visibility vis(scene);
    MethodOptions o = cheap("hierarchcal");
    try {
        runMethod(o, scene, vis);
        FAIL() << "no error for an unknown method";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("unknown method 'hierarchcal'"), std::string::npos) << what;
        EXPECT_NE(what.find("did you mean 'hierarchical'?"), std::string::npos) << what;
        EXPECT_NE(what.find("uniform, progressive, adaptive, hierarchical, hierarchical-dm"),
                  std::string::npos)
            << what;
    }
    o.method = "zzzzzzzzzz";
    try {
        runMethod(o, scene, vis);
        FAIL() << "no error for an unknown method";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
    }
}
