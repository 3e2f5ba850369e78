// pano-pack of a vis fit (pack/vis_pack.hpp).
#include "panorelight/pack/vis_pack.hpp"

#include <filesystem>

#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/fit/fit_info.hpp"
#include "panorelight/pack/pack.hpp"

namespace fs = std::filesystem;

namespace pano {

PackInfo pack_vis(const std::string& fit_dir, const std::string& out_dir, PackFormat format,
                  int png_level, const std::string& tool) {
  const FitInfo fit = read_fit_info(fit_dir);
  if (!surface_basis(fit.basis))
    throw_input(path_join(fit_dir, "fit.json"), "not a vis or traced fit");
  const std::string dsrc = path_join(fit_dir, kDirectVisFile);
  const DirectVisibility d = read_direct_visibility(dsrc);  // checked before anything is written
  if (d.bake_hash != fit.bake_hash)
    throw_input(dsrc, "from bake {}, the fit is from bake {}", d.bake_hash, fit.bake_hash);
  // The traced basis's proxy, checked against the fit's bake before anything is written.
  const std::string osrc = path_join(fit_dir, kOccludersFile);
  if (fit.basis == Basis::Traced) read_occluders(osrc, fit.bake_hash);
  make_dirs(out_dir);
  check_writable_dir(out_dir);
  fs::remove(fs::path(out_dir) / "pack.json");
  fs::remove_all(path_join(out_dir, kVisIndirectDir));
  const bool indirect = fit.clusters > 0;
  const PackInfo ind = indirect
                           ? pack_cpca(path_join(fit_dir, kVisIndirectDir),
                                       path_join(out_dir, kVisIndirectDir), format, png_level, tool)
                           : PackInfo{};
  // u8: the surface quantised (normals oct16, base colour sRGB 8-bit); u16, half: the fit's.
  if (format == PackFormat::U8)
    write_direct_visibility(path_join(out_dir, kDirectVisFile), d, tool, true);
  else
    link_or_copy_atomic(dsrc, path_join(out_dir, kDirectVisFile), "a pack carries it");
  PackInfo info = pack_info_of_fit(fit_dir, fit, format, tool);
  if (indirect) {
    info.clusters = ind.clusters;
    info.terms = ind.terms;
    info.indirect = kVisIndirectDir;
    info.indirect_grid = ind.grid_spec();
  }
  const std::string dpath = path_join(out_dir, kDirectVisFile);
  info.files.push_back({kDirectVisFile, fs::file_size(dpath), hash_file(dpath)});
  if (fit.basis == Basis::Traced) {  // lossless in every format: it is geometry
    const std::string opath = path_join(out_dir, kOccludersFile);
    link_or_copy_atomic(osrc, opath, "a traced pack carries it");
    info.files.push_back({kOccludersFile, fs::file_size(opath), hash_file(opath)});
  }
  for (const PackFile& f : ind.files)
    info.files.push_back({std::string(kVisIndirectDir) + "/" + f.name, f.bytes, f.hash});
  for (const PackFile& f : info.files) info.size_on_disk += f.bytes;
  info.extra_files = carry_extra_files(fit_dir, out_dir, true);
  write_pack_info(out_dir, info);  // last: the pack is complete
  return info;
}

}  // namespace pano
