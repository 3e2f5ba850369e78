// panorelight — pano-pack of a vis fit (fit/direct_vis.hpp): its indirect/ cpca model packed as
// cpca in the format (pack_cpca), direct.bin written again quantised for u8 (normals oct16, base
// colour sRGB 8-bit) or carried as it is for u16 and half; pack.json last, listing every file
// with its bytes and hash (size_on_disk: direct.bin and the indirect pack's files).
#pragma once
#include <string>

#include "panorelight/pack/pack_info.hpp"

namespace pano {

// Checks direct.bin (its bake) before anything is written. Throws Error.
PackInfo pack_vis(const std::string& fit_dir, const std::string& out_dir, PackFormat format,
                  int png_level, const std::string& tool);

}  // namespace pano
