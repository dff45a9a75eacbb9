#include "dualblock/geometry/geometry_model.h"

#include <gtest/gtest.h>

#include <string>

namespace dualblock {
namespace {

TEST(GeometryModel, CurveKindNames) {
  EXPECT_EQ(std::string(to_string(CurveKind::sharp)), "sharp");
  EXPECT_EQ(std::string(to_string(CurveKind::smooth)), "smooth");
  EXPECT_EQ(std::string(to_string(CurveKind::seam)), "seam");
}

TEST(GeometryModel, CountCurvesByKind) {
  GeometryModel g;
  EXPECT_EQ(g.count_curves(CurveKind::sharp), 0u);
  g.curves.resize(5);
  g.curves[1].kind = CurveKind::smooth;
  g.curves[3].kind = CurveKind::seam;
  g.curves[4].kind = CurveKind::smooth;
  EXPECT_EQ(g.count_curves(CurveKind::sharp), 2u);
  EXPECT_EQ(g.count_curves(CurveKind::smooth), 2u);
  EXPECT_EQ(g.count_curves(CurveKind::seam), 1u);
}

}  // namespace
}  // namespace dualblock
