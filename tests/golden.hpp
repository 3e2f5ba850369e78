// Golden-image checks (OpenImageIO's ImageBufAlgo::compare, the engine of idiff): an image a
// test produced against a committed reference under tests/data/golden/, with stated
// tolerances. On failure the absolute difference |actual − golden| is written to
// <build>/golden-diff/<name> for inspection. With PANO_UPDATE_GOLDEN=1 in the environment the
// actual image replaces the reference instead (review the change and commit it):
//   PANO_UPDATE_GOLDEN=1 ctest --test-dir build -R Golden
#pragma once
#include <string>

namespace pano::test {

struct GoldenTolerance {
  double fail = 2e-3;         // a pixel fails when any channel differs by more (absolute)
  double fail_percent = 0.5;  // at most this percentage of pixels may fail
  double mean = 2e-4;         // mean absolute difference over all channels
};

// "" when `actual` matches tests/data/golden/<name> within `tol` (or was just written as the
// new reference in update mode), else a message with the comparison's figures.
std::string check_golden(const std::string& actual, const std::string& name,
                         const GoldenTolerance& tol = {});

}  // namespace pano::test
