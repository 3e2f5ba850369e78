// pano-pack of a vis fit (pack/vis_pack.hpp).
#include "panorelight/pack/vis_pack.hpp"

#include <filesystem>

#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/fit/fit_info.hpp"

namespace fs = std::filesystem;

namespace pano {

PackInfo pack_vis(const std::string& fit_dir, const std::string& out_dir, const std::string& format,
                  int png_level, const std::string& tool) {
  const FitInfo fit = read_fit_info(fit_dir);
  if (fit.basis != "vis") throw_input(path_join(fit_dir, "fit.json"), "not a vis fit");
  const std::string dsrc = path_join(fit_dir, kDirectVisFile);
  const DirectVisibility d = read_direct_visibility(dsrc);  // checked before anything is written
  if (d.bake_hash != fit.bake_hash)
    throw_input(dsrc, "from bake {}, the fit is from bake {}", d.bake_hash, fit.bake_hash);
  make_dirs(out_dir);
  check_writable_dir(out_dir);
  fs::remove(fs::path(out_dir) / "pack.json");
  if (format != "u8" && format != "u16" && format != "half")
    throw_usage("--format must be u8, u16 or half (got '{}')", format);
  fs::remove_all(path_join(out_dir, kVisIndirectDir));
  const bool indirect = fit.clusters > 0;
  const PackInfo ind = indirect
                           ? pack_cpca(path_join(fit_dir, kVisIndirectDir),
                                       path_join(out_dir, kVisIndirectDir), format, png_level, tool)
                           : PackInfo{};
  // u8: the surface quantised (normals oct16, base colour sRGB 8-bit); u16, half: the fit's.
  if (format == "u8")
    write_direct_visibility(path_join(out_dir, kDirectVisFile), d, tool, true);
  else
    link_or_copy_atomic(dsrc, path_join(out_dir, kDirectVisFile), "a pack carries it");
  for (const char* name : {"emissive.exr", "points.exr"})
    copy_file_atomic(path_join(fit_dir, name), path_join(out_dir, name), "a pack carries it");
  nlohmann::ordered_json files = nlohmann::ordered_json::array();
  const std::string dpath = path_join(out_dir, kDirectVisFile);
  uint64_t total = fs::file_size(dpath);
  files.push_back({{"name", kDirectVisFile}, {"bytes", total}, {"hash", hash_file(dpath)}});
  for (const PackFile& f : ind.files) {
    const std::string name = std::string(kVisIndirectDir) + "/" + f.name;
    files.push_back({{"name", name}, {"bytes", f.bytes}, {"hash", f.hash}});
  }
  total += ind.size_on_disk;
  nlohmann::ordered_json j;
  j["format"] = format;
  j["basis"] = "vis";
  j["provenance"] = provenance_json(tool);
  if (indirect) j["clusters"] = ind.clusters, j["terms"] = ind.terms;
  j["grid"] = fit_grid_json(fit);
  j["indirect"] = indirect ? json(kVisIndirectDir) : json(nullptr);
  j["indirect_grid"] = indirect ? json(ind.grid) : json(nullptr);
  j["size"] = {fit.width, fit.height};
  j["mapping"] = mapping_name(fit.mapping);
  j["bake_hash"] = fit.bake_hash;
  j["fit"] = {{"dir", fit_dir}, {"fit_json_hash", hash_file(path_join(fit_dir, "fit.json"))}};
  j["files"] = files;
  j["size_on_disk"] = total;
  j["extra_files"] = {"emissive.exr", "points.exr"};
  if (carry_pointlight(fit_dir, out_dir)) j["extra_files"].push_back(kPointLightFile);
  j["conventions"] = fit_conventions_json("vis");
  write_json_file(path_join(out_dir, "pack.json"), j);  // last: the pack is complete
  return pack_info_from_json(j, path_join(out_dir, "pack.json"));
}

}  // namespace pano
