// The oracle registry: every registered name parses to its oracle and back,
// and an unknown name is refused with the registered ones.
#include <hrad/core/error.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <gtest/gtest.h>

#include <set>

namespace hrad {
using namespace hrad::hierarchy;
namespace {

TEST(OracleRegistry, NamesRoundTrip) {
    const std::vector<std::string> names = oracleNames();
    EXPECT_EQ(std::set<std::string>(names.begin(), names.end()),
              (std::set<std::string>{"f", "bf", "bounds", "coefficient"}));
    std::set<Oracle> seen;
    for (const std::string& n : names) {
        const Oracle o = parseOracle(n);
        EXPECT_EQ(toString(o), n);
        seen.insert(o);
    }
    EXPECT_EQ(seen.size(), names.size());
}

TEST(OracleRegistry, UnknownOracleNamesTheChoices) {
    try {
        parseOracle("magic");
        FAIL() << "no error";
    } catch (const Error& e) {
        const std::string what = e.what();
        for (const std::string& n : oracleNames()) EXPECT_NE(what.find(n), std::string::npos);
    }
}

}  // namespace
}  // namespace hrad
