// load's smooth_angle: which CAD curves count as smooth (followed by boundary sheets and smooth
// groups) on a prism whose top is two planes meeting at 20.4 degrees.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dualblock/session/report.h"
#include "dualblock/session/session.h"
#include "support/temp_dir.h"

using namespace dualblock;
using nlohmann::json;

namespace {

// Built-in kernel: the top ridge (1, 1.18) joins planes of slope +-0.18.
const char* kRidge =
    "Point(1)={0,0,0}; Point(2)={2,0,0}; Point(3)={2,1,0}; Point(4)={1,1.18,0}; Point(5)={0,1,0};\n"
    "Line(1)={1,2}; Line(2)={2,3}; Line(3)={3,4}; Line(4)={4,5}; Line(5)={5,1};\n"
    "Curve Loop(1)={1,2,3,4,5}; Plane Surface(1)={1};\n"
    "Extrude{0,0,1}{Surface{1};}\n";

TEST(SmoothAngle, DecidesWhetherTheRidgeIsSmooth) {
  dualblock::testing::TempDir dir;
  dir.write("ridge.geo", kRidge);
  const double ridge = 2 * std::atan(0.18) * 180 / std::numbers::pi;  // 20.41 degrees
  for (const double angle : {30.0, 15.0}) {
    Session session;
    json load = {{"cmd", "load"}, {"path", "ridge.geo"}, {"tets", 3000}};
    if (angle != 30.0) load["smooth_angle"] = angle;
    const Status s = session.execute(load, dir.path());
    ASSERT_TRUE(s.ok()) << s.error().message;
    const json r = session.report();
    EXPECT_EQ(r.at("geometry").at("curves"), 15);
    EXPECT_EQ(r.at("geometry").at("smooth_curves"), angle > ridge ? 1 : 0) << "smooth angle " << angle;
    // The entities list gives the angle that decided it.
    const json entities = geometry_entities_report(*session.model());
    std::size_t near_ridge = 0;
    for (const json& c : entities.at("curves"))
      if (std::abs(c.at("dihedral_deg").get<double>() - ridge) < 0.01) {
        ++near_ridge;
        EXPECT_EQ(c.at("kind"), angle > ridge ? "smooth" : "sharp");
      }
    EXPECT_EQ(near_ridge, 1u);
  }
}

TEST(SmoothAngle, MustBeBelowAHalfTurn) {
  dualblock::testing::TempDir dir;
  dir.write("ridge.geo", kRidge);
  Session session;
  const Status s = session.execute({{"cmd", "load"}, {"path", "ridge.geo"}, {"smooth_angle", 200}}, dir.path());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("'smooth_angle' must be below 180"), std::string::npos) << s.error().message;
  EXPECT_EQ(session.model(), nullptr);
}

}  // namespace
