#include <gtest/gtest.h>

#include "dualblock/io/load_model.h"
#include "dualblock/io/vtk_writer.h"
#include "dualblock/session/session.h"
#include "support/temp_dir.h"

using namespace dualblock;
using nlohmann::json;
using dualblock::testing::shared_model;

namespace {

TEST(FrameCommand, NeedsAModel) {
  Session session;
  auto ok = session.execute(json{{"cmd", "frame"}}, ".");
  ASSERT_FALSE(ok.ok());
  EXPECT_NE(ok.error().message.find("no model is loaded"), std::string::npos);
}

TEST(FrameCommand, FileSourceWithoutFramesIsAClearError) {
  Session session;
  ASSERT_TRUE(session.execute(json{{"cmd", "load"}, {"path", shared_model("hexme/s01o_cube.geo").string()}, {"tets", 2000}}, ".").ok());
  auto ok = session.execute(json{{"cmd", "frame"}, {"source", "file"}}, ".");
  ASSERT_FALSE(ok.ok());
  EXPECT_NE(ok.error().message.find("carries no frames"), std::string::npos) << ok.error().message;
  EXPECT_EQ(session.frames(), nullptr);  // a failed command changes nothing
  auto bad = session.execute(json{{"cmd", "frame"}, {"source", "magic"}}, ".");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("must be one of generate, file"), std::string::npos) << bad.error().message;
}

TEST(FrameCommand, GmdsSampleFramesHaveNoSingularity) {
  Session session;
  ASSERT_TRUE(session.execute(json{{"cmd", "load"}, {"path", shared_model("gmds/simpleCubeV2_FF.vtk").string()}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "frame"}, {"source", "file"}}, ".").ok());
  const json r = session.report();
  EXPECT_EQ(r.at("frame").at("source"), "file");
  EXPECT_EQ(r.at("singularity").at("singular_tets"), 0);
  EXPECT_LT(r.at("frame").at("max_file_deviation_deg").get<double>(), 1e-3);  // GMDS wrote orthonormal frames
  EXPECT_TRUE(r.at("timings_s").contains("frame"));
  // Orthonormal frames: every axis unit and orthogonal.
  const FrameField& field = session.frames()->field;
  ASSERT_EQ(field.size(), 249u);
  for (std::size_t v = 0; v < field.size(); ++v) {
    const Eigen::Matrix3d m = field.rotations[v].toRotationMatrix();
    EXPECT_LT((m.transpose() * m - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(m.determinant(), 1.0, 1e-12);
  }
}

TEST(FrameCommand, CylinderHasFourValence3LinesCapToCap) {
  Session session;
  ASSERT_TRUE(session.execute(json{{"cmd", "load"}, {"path", shared_model("hexme/s15o_cylinder.stp").string()}, {"tets", 20000}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "frame"}}, ".").ok());
  const json r = session.report();
  const json& s = r.at("singularity");
  EXPECT_EQ(s.at("lines"), 4);
  EXPECT_EQ(s.at("points_interior"), 0);
  EXPECT_EQ(s.at("points_boundary"), 0);
  EXPECT_EQ(s.at("lines_3_5"), 0);
  for (const json& line : s.at("line_list")) {
    EXPECT_EQ(line.at("valence"), 3);
    // Parallel to the axis (z), from cap (z = 0) to cap (z = 30).
    EXPECT_GT(std::abs(line.at("direction")[2].get<double>()), 0.95);
    ASSERT_EQ(line.at("ends").size(), 2u);
    double z0 = line.at("ends")[0].at("at")[2], z1 = line.at("ends")[1].at("at")[2];
    if (z0 > z1) std::swap(z0, z1);
    EXPECT_EQ(line.at("ends")[0].at("kind"), "boundary");
    EXPECT_EQ(line.at("ends")[1].at("kind"), "boundary");
    EXPECT_LT(z0, 2.0);
    EXPECT_GT(z1, 28.0);
  }
  EXPECT_LT(r.at("frame").at("alignment_deg_max").get<double>(), 1.0);
}

TEST(FrameCommand, ExportedFieldReadsBackTheSame) {
  dualblock::testing::TempDir dir;
  Session session;
  ASSERT_TRUE(session.execute(json{{"cmd", "load"}, {"path", shared_model("hexme/s02o_prism.geo").string()}, {"tets", 6000}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "frame"}}, ".").ok());
  const auto path = dir.path() / "field.vtk";
  const Model& model = *session.model();
  const FrameStage& stage = *session.frames();
  ASSERT_TRUE(write_frame_field_vtk(path, model.mesh, model.geometry, stage.field, &stage.singularities).ok());
  ASSERT_TRUE(write_singularity_graph_vtk(dir.path() / "lines.vtk", model.mesh, stage.singularities).ok());

  Session again;
  ASSERT_TRUE(again.execute(json{{"cmd", "load"}, {"path", path.string()}}, ".").ok());
  ASSERT_TRUE(again.execute(json{{"cmd", "frame"}, {"source", "file"}}, ".").ok());
  const json a = session.report(), b = again.report();
  EXPECT_EQ(b.at("geometry").at("source"), "colors");
  EXPECT_EQ(a.at("geometry").at("surfaces"), b.at("geometry").at("surfaces"));
  EXPECT_EQ(a.at("mesh").at("tets"), b.at("mesh").at("tets"));
  EXPECT_EQ(a.at("singularity").at("singular_tets"), b.at("singularity").at("singular_tets"));
  EXPECT_EQ(a.at("singularity").at("lines"), b.at("singularity").at("lines"));
  EXPECT_NEAR(a.at("frame").at("energy").get<double>(), b.at("frame").at("energy").get<double>(),
              1e-9 * a.at("frame").at("energy").get<double>());
}

}  // namespace
