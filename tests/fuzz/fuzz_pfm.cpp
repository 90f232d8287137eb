// libFuzzer target for the PFM reader (hrad image-error reads references
// with it): any input either reads or throws hrad::Error, whatever size its
// header claims; nothing else (crash, hang, out of memory) is allowed.
#include "fuzz_support.h"

#include <hrad/core/error.h>
#include <hrad/core/image.h>

#include <cstdint>
#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::filesystem::path path = hrad::fuzz::scratchDir("pfm") / "image.pfm";
    hrad::fuzz::writeInput(path, data, size);
    try {
        const hrad::Image img = hrad::readPfm(path);
        if (img.pixels.size() != std::size_t(img.width) * std::size_t(img.height)) __builtin_trap();
    } catch (const hrad::Error&) {
    }
    return 0;
}
