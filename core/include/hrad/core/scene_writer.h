// Writing a Scene back out as OBJ+MTL or MGF (`hrad convert`): patches in
// their order, objects (OBJ `o`, MGF nested `o` from the "a/b/c" paths) and
// materials kept.
#pragma once

#include <hrad/core/scene.h>

#include <filesystem>
#include <string>
#include <vector>

namespace hrad {

/// Write `scene` as OBJ to `path` and its materials to the MTL file beside
/// it (same stem). MTL has no two-sided flag: the names of two-sided
/// materials are returned, for a TOML scene file to declare them.
std::vector<std::string> writeObj(const Scene& scene, const std::filesystem::path& path,
                                  const std::string& comment = "");

/// Write `scene` as MGF 2.0: materials as colour (CIE xy of the linear RGB,
/// mgf_color.h) and rd / ed (the inverse of the reader's mapping), `sides`
/// from the two-sided flag, one `f` per patch.
void writeMgf(const Scene& scene, const std::filesystem::path& path,
              const std::string& comment = "");

}  // namespace hrad
