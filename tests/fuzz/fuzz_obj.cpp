// libFuzzer target for the OBJ and MTL readers: any input either loads or
// throws hrad::InputError; nothing else (crash, hang, other exception) is allowed.
#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/obj_loader.h>

#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool quiet = (hrad::setQuiet(true), true);
    (void)quiet;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    // The first half (up to a form feed) is MTL, the rest OBJ, so that both
    // readers and their interplay (usemtl lookups) are explored.
    const std::size_t split = text.find('\f');
    hrad::Scene scene;
    try {
        if (split != std::string_view::npos)
            hrad::parseMtl(text.substr(0, split), "fuzz.mtl", scene);
        hrad::parseObj(split == std::string_view::npos ? text : text.substr(split + 1), "fuzz.obj",
                       {}, scene);
        hrad::validateScene(scene);
    } catch (const hrad::Error&) {
    }
    return 0;
}
