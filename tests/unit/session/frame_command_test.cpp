#include <gtest/gtest.h>

#include <fmt/format.h>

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

namespace {

// A second `frame` traces the sheets again from their commands on the new field, keeping their ids;
// a sheet that now stops is reported (frame.retraced, a warning); one that cannot be traced fails
// the command, which then changes nothing.
TEST(FrameCommand, ANewFieldRetracesTheSheets) {
  std::vector<std::string> warnings;
  SessionOptions options;
  options.callbacks.log = [&](LogLevel level, const std::string& text) {
    if (level == LogLevel::warning) warnings.push_back(text);
  };
  Session session(options);
  const auto cylinder = shared_model("hexme/s15o_cylinder.stp").string();
  ASSERT_TRUE(session.execute(json{{"cmd", "load"}, {"path", cylinder}, {"tets", 5000}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "frame"}, {"tau", 1}}, ".").ok());
  // A point on a singular line of this field (tau 1: the lines lie at radius ~7.4, at tau 16 ~4.7).
  const SingularityGraph& lines_tau1 = session.frames()->singularities;
  ASSERT_FALSE(lines_tau1.lines.empty());
  const auto& chain = lines_tau1.lines[0].tets;
  const Vec3 on_line = session.model()->mesh.tet_centroid(chain[chain.size() / 2]);
  const json across = {{"cmd", "sheet"}, {"at", {0.1, 1, 15}}, {"dir", {0, 1, 0}}};
  ASSERT_TRUE(session.execute(across, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "boundary_sheet"}, {"at", {10, 0, 15}}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "remove_sheet"}, {"id", 2}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "sheet"}, {"at", {0.1, 0.1, 15}}, {"dir", {0, 0, 1}}}, ".").ok());
  ASSERT_EQ(session.sheets().size(), 2u);
  EXPECT_EQ(session.sheets()[0].sheet->status, SheetStatus::closed);
  const std::size_t tets_before = session.sheets()[0].sheet->tets().size();
  ASSERT_TRUE(session.execute(json{{"cmd", "check"}}, ".").ok());
  warnings.clear();

  ASSERT_TRUE(session.execute(json{{"cmd", "frame"}, {"tau", 16}}, ".").ok());
  ASSERT_EQ(session.sheets().size(), 2u);  // not dropped
  EXPECT_EQ(session.sheets()[0].id, 1u);
  EXPECT_EQ(session.sheets()[1].id, 3u);
  EXPECT_EQ(session.sheets()[0].command, across);
  EXPECT_EQ(session.sheets()[0].sheet->status, SheetStatus::stopped);  // this field's lines lie across it
  EXPECT_EQ(session.sheets()[1].sheet->status, SheetStatus::closed);
  EXPECT_EQ(session.check(), nullptr);
  const json r = session.report();
  const json& retraced = r.at("frame").at("retraced");
  ASSERT_EQ(retraced.size(), 2u);
  EXPECT_EQ(retraced[0].at("id"), 1);
  EXPECT_EQ(retraced[0].at("was"), "closed");
  EXPECT_EQ(retraced[0].at("status"), "stopped");
  EXPECT_EQ(retraced[0].at("tets_before"), tets_before);
  EXPECT_EQ(retraced[0].at("tets"), session.sheets()[0].sheet->tets().size());
  EXPECT_EQ(retraced[1].at("status"), "closed");
  ASSERT_EQ(r.at("sheets").size(), 2u);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("sheet 1"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("now stops"), std::string::npos) << warnings[0];
  // The next id is still 4.
  ASSERT_TRUE(session.execute(json{{"cmd", "sheet"}, {"at", {0.1, 0.1, 10}}, {"dir", {0, 0, 1}}}, ".").ok());
  EXPECT_EQ(session.sheets().back().id, 4u);
  ASSERT_TRUE(session.execute(json{{"cmd", "remove_sheet"}, {"id", 4}}, ".").ok());

  // Undo goes back to the first field and its own sheets; redo to the new ones.
  const FrameStage* tau16 = session.frames();
  const DualSheet* stopped = session.sheets()[0].sheet.get();
  ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  EXPECT_NE(session.frames(), tau16);
  EXPECT_EQ(session.sheets()[0].sheet->status, SheetStatus::closed);
  EXPECT_NE(session.check(), nullptr);
  ASSERT_TRUE(session.execute(json{{"cmd", "redo"}}, ".").ok());
  EXPECT_EQ(session.frames(), tau16);
  EXPECT_EQ(session.sheets()[0].sheet.get(), stopped);

  // A sheet picked on what is a singular line of the tau-1 field cannot be traced there.
  const json on_line_sheet = {{"cmd", "sheet"}, {"at", {on_line[0], on_line[1], on_line[2]}}, {"dir", {0, 0, 1}}};
  ASSERT_TRUE(session.execute(on_line_sheet, ".").ok());
  const std::uint32_t picked = session.sheets().back().id;
  const std::size_t journal = session.journal().size();
  auto refused = session.execute(json{{"cmd", "frame"}, {"tau", 1}}, ".");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find(fmt::format("sheet {} cannot be traced on the new field", picked)), std::string::npos)
      << refused.error().message;
  EXPECT_NE(refused.error().message.find("nothing changed"), std::string::npos) << refused.error().message;
  EXPECT_EQ(session.frames(), tau16);  // nothing changed
  EXPECT_EQ(session.sheets().size(), 3u);
  EXPECT_EQ(session.journal().size(), journal);
}

}  // namespace
