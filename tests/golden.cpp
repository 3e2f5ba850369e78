// Golden-image checks (golden.hpp).
#include "golden.hpp"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "testutil.hpp"

namespace fs = std::filesystem;

namespace pano::test {

std::string check_golden(const std::string& actual, const std::string& name,
                         const GoldenTolerance& tol) {
  const std::string golden = data_path("golden/" + name);
  const char* update = std::getenv("PANO_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    fs::copy_file(actual, golden, fs::copy_options::overwrite_existing);
    std::printf("golden: updated %s\n", golden.c_str());
    return "";
  }
  if (!fs::exists(golden))
    return fmt::format("no reference {} (PANO_UPDATE_GOLDEN=1 writes it)", golden);
  OIIO::ImageBuf a(actual), g(golden);
  if (!a.read() || !g.read())
    return fmt::format("cannot read {} or {}: {}{}", actual, golden, a.geterror(), g.geterror());
  if (a.spec().width != g.spec().width || a.spec().height != g.spec().height ||
      a.spec().nchannels != g.spec().nchannels)
    return fmt::format("{}: {}x{}x{} against the reference's {}x{}x{}", name, a.spec().width,
                       a.spec().height, a.spec().nchannels, g.spec().width, g.spec().height,
                       g.spec().nchannels);
  auto r = OIIO::ImageBufAlgo::compare(a, g, float(tol.fail), float(tol.fail));
  const double npix = double(a.spec().width) * a.spec().height;
  const double failed = 100.0 * double(r.nfail) / npix;
  // OIIO sets r.error whenever a pixel fails (nfail > 0), so it is not the test: the stated
  // share of failing pixels is (the sizes were checked above).
  if (failed <= tol.fail_percent && r.meanerror <= tol.mean) return "";
  const fs::path diff = fs::path(PANO_BUILD_DIR) / "golden-diff" / name;
  fs::create_directories(diff.parent_path());
  OIIO::ImageBufAlgo::absdiff(a, g).write(diff.string());
  return fmt::format(
      "{}: {:.3g}% of pixels differ by more than {:g} (allowed {:g}%), mean error {:.3g} "
      "(allowed {:g}), max {:.3g} at ({}, {}) channel {}; difference image {}",
      name, failed, tol.fail, tol.fail_percent, r.meanerror, tol.mean, r.maxerror, r.maxx, r.maxy,
      r.maxc, diff.string());
}

}  // namespace pano::test
