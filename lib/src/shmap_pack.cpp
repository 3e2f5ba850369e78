// Hook for OUT/pack (shmap.hpp): load_shmaps() calls load_packed_shmaps() when the folder holds
// pack.json. This stub refuses until the pack helper implements it (here, or in pack.cpp after
// deleting this file).
#include "panorelight/error.hpp"
#include "panorelight/shmap.hpp"

namespace pano {

ShMaps load_packed_shmaps(const std::string& dir) {
  throw_input(dir, "packed SH maps (pack.json) are not supported by this build yet");
}

}  // namespace pano
