// boundary_sheet's user choices through the session: the smooth neighbours it follows (or not) and
// the offset, on a part whose flat faces continue a round top through tangent curves.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dualblock/session/session.h"
#include "support/temp_dir.h"

using namespace dualblock;
using nlohmann::json;

namespace {

struct RoundTopSession {
  dualblock::testing::TempDir dir;
  Session session;
  RoundTopSession() {
    // A 2 x 1 x 1 box with a half cylinder r 1 on top: the box's x faces are tangent to it.
    std::ofstream(dir.path() / "round_top.geo") << "SetFactory(\"OpenCASCADE\");\n"
                                                   "Box(1) = {-1, 0, 0, 2, 1, 1};\n"
                                                   "Cylinder(2) = {0, 0, 1, 0, 1, 0, 1};\n"
                                                   "BooleanUnion{ Volume{1}; Delete; }{ Volume{2}; Delete; }\n";
    for (const json& cmd : {json{{"cmd", "load"}, {"path", "round_top.geo"}, {"tets", 8000}}, json{{"cmd", "frame"}}}) {
      const Status s = session.execute(cmd, dir.path());
      EXPECT_TRUE(s.ok()) << s.error().message;
    }
  }
  json sheet(const json& command) {
    const Status s = session.execute(command, dir.path());
    EXPECT_TRUE(s.ok()) << command.dump() << ": " << (s.ok() ? "" : s.error().message);
    return session.report().at("sheets").back();
  }
};

std::vector<double> bbox(const json& sheet) { return sheet.at("bbox").get<std::vector<double>>(); }

TEST(BoundarySheetChoice, FollowsTheRoundTopOrStaysOnItsFace) {
  RoundTopSession t;
  // The round top's two singular lines run along y at r ~0.8 from its axis: an offset of 0.1 passes
  // under them. From the face x = 1: over the whole smooth component (x = 1, the round top, x = -1)...
  const json around = t.sheet({{"cmd", "boundary_sheet"}, {"at", {1, 0.5, 0.5}}, {"offset", 0.1}});
  EXPECT_EQ(around.at("status"), "closed");
  EXPECT_DOUBLE_EQ(around.at("offset").get<double>(), 0.1);
  EXPECT_LT(bbox(around)[0], -0.85);  // down the far face
  EXPECT_GT(bbox(around)[5], 1.85);   // over the top (r 1 - 0.1 above z = 1)
  // ...or over x = 1 only: the plane x = 0.9, bending round the face's top edge into the round top.
  const json confined = t.sheet({{"cmd", "boundary_sheet"}, {"at", {1, 0.5, 0.5}}, {"offset", 0.1}, {"follow_smooth", false}});
  EXPECT_EQ(confined.at("status"), "closed");
  EXPECT_GT(bbox(confined)[0], 0.8);
  EXPECT_LT(bbox(confined)[3], 1.0 + 1e-9);
  EXPECT_LT(bbox(confined)[5], 1.15);
  EXPECT_NEAR(bbox(confined)[1], 0.0, 1e-9);  // from y = 0 to y = 1
  EXPECT_NEAR(bbox(confined)[4], 1.0, 1e-9);
}

TEST(BoundarySheetChoice, PlaneSheetCutsThePartAlongThePlane) {
  RoundTopSession t;
  const json plane = t.sheet({{"cmd", "plane_sheet"}, {"at", {0.3, 0.5, 0.5}}, {"normal", {1, 0, 0}}});
  EXPECT_EQ(plane.at("kind"), "plane");
  EXPECT_EQ(plane.at("status"), "closed");
  EXPECT_NEAR(bbox(plane)[0], 0.3, 1e-9);
  EXPECT_NEAR(bbox(plane)[3], 0.3, 1e-9);
  EXPECT_GT(bbox(plane)[5], 1.9);  // up through the round top (z = 1 + sqrt(1 - 0.09) = 1.954)
  // Undone like any sheet.
  ASSERT_TRUE(t.session.execute({{"cmd", "undo"}}, t.dir.path()).ok());
  EXPECT_TRUE(t.session.report().at("sheets").empty());
  const Status zero = t.session.execute({{"cmd", "plane_sheet"}, {"at", {0.3, 0.5, 0.5}}, {"normal", {0, 0, 0}}}, t.dir.path());
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find("'normal' must not be the zero vector"), std::string::npos) << zero.error().message;
}

TEST(BoundarySheetChoice, BadChoicesNameWhatIsWrong) {
  RoundTopSession t;
  const Status unknown = t.session.execute({{"cmd", "boundary_sheet"}, {"at", {1, 0.5, 0.5}}, {"surfaces", {99}}}, t.dir.path());
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("surface 99 does not exist"), std::string::npos) << unknown.error().message;
  EXPECT_TRUE(t.session.report().at("sheets").empty());  // nothing accepted
}

}  // namespace
