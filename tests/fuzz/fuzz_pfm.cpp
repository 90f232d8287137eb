// libFuzzer target for the PFM reader (hrad image-error reads references
// with it): any input either reads or throws hrad::Error, whatever size its
// header claims; nothing else (crash, hang, out of memory) is allowed.
#include <hrad/core/error.h>
#include <hrad/core/output.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("hrad-fuzz-" + std::to_string(getpid()) + ".pfm");
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        const hrad::Image img = hrad::readPfm(path);
        if (img.pixels.size() != std::size_t(img.width) * std::size_t(img.height)) __builtin_trap();
    } catch (const hrad::Error&) {
    }
    return 0;
}
