// libFuzzer target for the surface-point CSV reader of `hrad reference
// --points` and `solve --reference`: any input either gives points on the
// built-in Cornell box with values, or throws hrad::Error; nothing else.
#include "fuzz_support.h"

#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/evaluation/reference_points.h>

#include <cstdint>

using namespace hrad::evaluation;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool quiet = (hrad::setQuiet(true), true);
    (void)quiet;
    static const hrad::Scene scene = hrad::builtinScene("cornell");
    static const std::string path = (hrad::fuzz::scratchDir("csv") / "points.csv").string();
    hrad::fuzz::writeInput(path, data, size);
    try {
        const hrad::evaluation::ReferenceInput in = hrad::evaluation::referenceFromCsv(scene, path);
        if (in.values.size() != in.points.size()) __builtin_trap();
    } catch (const hrad::Error&) {
    }
    return 0;
}
