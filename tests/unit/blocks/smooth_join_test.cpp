// Block faces across a tangent join (a round top continuing two flat faces through smooth curves):
// the face's nodes share no surface, yet it lies on the boundary. Without the smooth groups of
// BlockFace::surfaces the blocks left "gaps" there and the hex mesh could not project onto them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;

namespace {

TEST(BlocksSmoothJoin, RoundTopSlabBlocksAcrossItsTangentCurves) {
  const auto dir = std::filesystem::temp_directory_path() / "dualblock_smooth_join_test";
  std::filesystem::create_directories(dir);
  {
    // A 2 x 1 x 1 box with a half cylinder r 1 on top: the box's x faces are tangent to it.
    std::ofstream geo(dir / "round_top.geo");
    geo << "SetFactory(\"OpenCASCADE\");\n"
           "Box(1) = {-1, 0, 0, 2, 1, 1};\n"
           "Cylinder(2) = {0, 0, 1, 0, 1, 0, 1};\n"
           "BooleanUnion{ Volume{1}; Delete; }{ Volume{2}; Delete; }\n";
  }
  Session session;
  for (const json& cmd : {json{{"cmd", "load"}, {"path", "round_top.geo"}, {"tets", 8000}}, json{{"cmd", "frame"}},
                          json{{"cmd", "sheet"}, {"at", {0.03, 0.52, 0.8}}, {"dir", {1, 0, 0}}},
                          json{{"cmd", "sheet"}, {"at", {0.03, 0.52, 0.8}}, {"dir", {0, 1, 0}}},
                          json{{"cmd", "sheet"}, {"at", {0.03, 0.52, 0.8}}, {"dir", {0, 0, 1}}},
                          json{{"cmd", "blocks"}}, json{{"cmd", "hex"}, {"cells", 3}}}) {
    const Status s = session.execute(cmd, dir);
    ASSERT_TRUE(s.ok()) << cmd.dump() << ": " << s.error().message;
  }
  const json r = session.report();
  EXPECT_EQ(r.at("geometry").at("smooth_curves"), 2);
  EXPECT_EQ(r.at("blocks").at("count"), 1);
  EXPECT_EQ(r.at("blocks").at("conforming"), true) << r.at("blocks").at("problems").dump();
  EXPECT_EQ(r.at("hex").at("inverted"), 0);
  EXPECT_LT(r.at("hex").at("max_boundary_distance").get<double>(), 1e-6);

  // The top face runs over the round top and down the tangent flat faces: on a smooth group.
  ASSERT_NE(session.blocks(), nullptr);
  const BlockStructure& blocks = session.blocks()->blocks;
  std::size_t across = 0;
  for (const BlockFace& f : blocks.faces) {
    if (f.on.dim != 2) continue;
    ASSERT_FALSE(f.surfaces.empty());
    EXPECT_EQ(f.surfaces.front(), f.on.id);
    across += f.surfaces.size() > 1;
  }
  EXPECT_GE(across, 1u);
  std::filesystem::remove_all(dir);
}

}  // namespace
