// The closed sets' names (basis, pack format, ycube format, point and directional light
// models): every value's name parses back to it, and an unknown name is refused as a usage
// error naming the option, or as bad input naming the file.
#include <gtest/gtest.h>

#include <string>

#include "panorelight/core/error.hpp"
#include "panorelight/fit/basis.hpp"
#include "panorelight/pack/pack_info.hpp"
#include "panorelight/pack/ycube.hpp"
#include "panorelight/relight/point_model.hpp"

using namespace pano;

namespace {

template <class F>
void expect_refused(F parse, Exit code, const std::string& names) {
  try {
    parse();
    ADD_FAILURE() << "accepted an unknown name";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Enums, NamesRoundTripAndUnknownNamesAreRefused) {
  for (Basis b : {Basis::Sh, Basis::Cpca, Basis::Vis, Basis::Traced})
    EXPECT_EQ(parse_basis(basis_name(b), "--basis"), b);
  expect_refused([] { parse_basis("pca", "--basis"); }, Exit::Usage, "--basis pca");
  expect_refused([] { parse_basis("pca", "fit.json"); }, Exit::BadInput, "'pca'");

  for (PackFormat f : {PackFormat::U8, PackFormat::U16, PackFormat::Half})
    EXPECT_EQ(parse_pack_format(pack_format_name(f), "--format"), f);
  expect_refused([] { parse_pack_format("u4", "--format"); }, Exit::Usage, "--format 'u4'");

  for (YcubeFormat f : {YcubeFormat::Float, YcubeFormat::U8})
    EXPECT_EQ(parse_ycube_format(ycube_format_name(f), "--format"), f);
  expect_refused([] { parse_ycube_format("half", "--format"); }, Exit::Usage, "float or u8");
  expect_refused([] { parse_ycube_format("half", "ycube.json"); }, Exit::BadInput,
                 "unknown format 'half'");

  for (PointModel m : {PointModel::Auto, PointModel::Nearfield, PointModel::Seed})
    EXPECT_EQ(parse_point_model(point_model_name(m)), m);
  expect_refused([] { parse_point_model("near"); }, Exit::Usage, "--point-model near");

  for (DirectionalModel m : {DirectionalModel::Basis, DirectionalModel::Nearfield})
    EXPECT_EQ(parse_directional_model(directional_model_name(m)), m);
  expect_refused([] { parse_directional_model("sh"); }, Exit::Usage, "--directional-model sh");
}
